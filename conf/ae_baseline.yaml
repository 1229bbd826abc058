# @package ae_baseline
# The paper's AE baseline (§"Comparing Methods"): k-means over the map's reference images, one AE per
# cluster trained at 128x128, LoC = per-pixel reconstruction error. Trained by
#   python -m lcdicd_zoo train model=ae_baseline ae_baseline.k=10
# or by eval when missing (eval.train_missing=true). Paper: k in {1, 5, 10, 15}, generic, 128x128.
k: 10                          # number of k-means clusters (AEs per group)
variant: generic               # generic: one set of k AEs over all seasons' references; season_specific: k per reference season
descriptor:                    # what k-means clusters on
  kind: thumbnail              # thumbnail (resized RGB pixels) | generic_ae (the generic AE's L2-normalised feature)
  size: [12, 16]               # (H, W) of the thumbnail
kmeans:
  n_init: 10                   # k-means++ restarts (scikit-learn), seeded by the run's seed
  max_iter: 300                # Lloyd iterations per restart
network:                       # each cluster's AE (same architecture as the generic AE)
  channels: [128, 64, 32, 16]  # encoder channels, stride-2 convs; decoder mirrors them
  kernel_size: 3               # convolution kernel (odd)
  norm: batch                  # batch | instance | group | none
  input_size: [128, 128]       # (H, W): the paper's 128x128
optimizer: adam                # adam | adamw | sgd
lr: 0.002                      # learning rate
weight_decay: 0.0              # L2 weight decay
scheduler: cosine              # none | cosine
batch_size: 16                 # images per batch; a smaller cluster trains on one smaller batch per epoch
max_epochs: 12                 # epochs per cluster AE unless trainer.max_epochs is set
num_workers: 0                 # DataLoader workers
n_previews: 4                  # unused by cluster AEs (no validation split: every reference is background)
inner_progress: false          # show Lightning's bar inside each cluster's fit (the outer bar counts AEs)
checkpoint_dir: null           # an exported ae_baseline folder (manifest.json) to use as is
cache_dir: null                # model cache root (null: $LCDICD_ZOO_CACHE or ~/.cache/lcdicd_zoo)
