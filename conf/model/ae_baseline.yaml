# @package ae_baseline
# The paper's AE baseline (§"Comparing Methods"): k-means over the map's reference images, one AE per cluster at 128x128, LoC = per-pixel reconstruction error.
#   python -m lcdicd_zoo train model=ae_baseline ae_baseline.k=10
# or trained by eval when missing (eval.train_missing=true). Paper: k in {1, 5, 10, 15}, generic, 128x128.
_target_: lcdicd_zoo.models.ae_baseline.trainable.AEBaselineTrainable
_recursive_: false             # module and generic_ae stay configs: one fresh AE per cluster
name: ae_baseline              # this file's name: the model cache folder and `train model=ae_baseline`
k: 10                          # number of k-means clusters (AEs per group)
variant: generic               # generic: one set of k AEs over all seasons' references; season_specific: k per reference season
descriptor:                    # what k-means clusters on
  kind: thumbnail              # thumbnail (resized RGB pixels) | generic_ae (the generic AE's L2-normalised feature)
  size: [12, 16]               # (H, W) of the thumbnail
kmeans:
  n_init: 10                   # k-means++ restarts (scikit-learn), seeded by the run's seed
  max_iter: 300                # Lloyd iterations per restart
module:                        # each cluster's LightningModule (the generic AE's architecture; no validation split)
  _target_: lcdicd_zoo.models.generic_ae.lightning_model.GenericAE
  net:
    _target_: lcdicd_zoo.models.generic_ae.torch_model.ConvAutoencoder
    channels: [128, 64, 32, 16]  # encoder channels, stride-2 convs; decoder mirrors them
    kernel_size: 3             # convolution kernel (odd)
    norm: batch                # batch | instance | group | none
    input_size: [128, 128]     # (H, W): the paper's 128x128
  optimizer:
    _target_: torch.optim.Adam
    _partial_: true
    lr: 0.002                  # learning rate
    weight_decay: 0.0          # L2 weight decay
  scheduler:
    _target_: torch.optim.lr_scheduler.CosineAnnealingLR
    _partial_: true
    T_max: null                # set from the budget: its epochs (kind=epochs, stepped per epoch) or steps (stepped per step)
budget:                        # each cluster AE's training budget (lcdicd_zoo.training.budget); the defaults were picked on data.generator.seed=1 within the main job's 5 minutes (README, "Table A")
  kind: steps                  # epochs: `epochs` passes over the cluster (the paper's; a 44-image cluster gets 36 steps at 12 epochs, k=1's 440 images 336); steps: exactly `steps` optimiser steps per cluster AE whatever its size; converge: until the training loss settles, at most `steps`
  epochs: 12                   # kind=epochs: passes over the cluster (the paper's budget: ae_baseline.budget.kind=epochs ae_baseline.init=scratch)
  steps: 24                    # kind=steps: optimiser steps per cluster AE; kind=converge: the cap
  patience: 3                  # kind=converge: windows in a row without improvement before it stops
  window: 10                   # kind=converge: optimiser steps per window (their mean training loss is compared)
  min_delta: 0.01              # kind=converge: a window improves on the best when its mean loss is below (1 - min_delta) x the best
init: shared                   # scratch: every cluster AE starts from a fresh seeded network (the paper); shared: from one AE fit on every map reference; generic_ae: from the generic AE (train role; LCD-ICD's own, so free when both run; needs the same module.net); both then fine-tune on the cluster with `budget` (deviations from the paper)
shared_budget:                 # init=shared: the shared AE's budget (same keys as budget; its own cache entry, shared by every k and variant)
  kind: steps                  # 120 optimiser steps over all map references (epochs 12 would be the generic k=1 AE: 336 steps)
  epochs: 12                   # kind=epochs: passes over every map reference
  steps: 120                   # kind=steps: optimiser steps; kind=converge: the cap
  patience: 3                  # kind=converge: windows without improvement before it stops
  window: 10                   # kind=converge: optimiser steps per window
  min_delta: 0.01              # kind=converge: relative improvement that counts
batch_size: 16                 # images per batch; a smaller cluster trains on one smaller batch per epoch
num_workers: 0                 # DataLoader workers (seeded: the weights do not depend on it)
inner_progress: false          # show Lightning's bar inside each cluster's fit (the outer bar counts AEs)
generic_ae: ${generic_ae}      # the generic AE's model config, built only for descriptor.kind=generic_ae
checkpoint: null               # a folder exported by `train` (holds manifest.json) to use as is, instead of the cache
