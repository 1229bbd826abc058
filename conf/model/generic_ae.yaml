# @package generic_ae
# The generic autoencoder (paper §"BoLF Representation"): trained on the benchmark's train images only; its bottleneck is feature=generic_ae.
#   python -m lcdicd_zoo train model=generic_ae [generic_ae.max_epochs=30]
# Defaults are sized for the CPU budget of the main job; +experiment=paper_sizes restores 256x256.
_target_: lcdicd_zoo.models.generic_ae.trainable.GenericAETrainable
_recursive_: false             # module stays a config: each fit builds a fresh, seeded network
name: generic_ae               # this file's name: the model cache folder and `train model=generic_ae`
module:                        # the LightningModule trained (lightning_model.GenericAE)
  _target_: lcdicd_zoo.models.generic_ae.lightning_model.GenericAE
  net:                         # the plain nn.Module (torch_model.ConvAutoencoder)
    _target_: lcdicd_zoo.models.generic_ae.torch_model.ConvAutoencoder
    channels: [128, 64, 32, 16]  # encoder channels, one stride-2 conv each (paper: 128-64-32-16); decoder mirrors them
    kernel_size: 3             # convolution kernel (odd)
    norm: batch                # batch | instance | group | none, after each conv but the last decoder layer
    input_size: [128, 128]     # (H, W) images and crops are resized to (paper: 256x256); divisible by 16
  optimizer:                   # called with the network's parameters
    _target_: torch.optim.Adam
    _partial_: true
    lr: 0.002                  # learning rate
    weight_decay: 0.0          # L2 weight decay
  scheduler:                   # stepped once per epoch; null for a constant learning rate
    _target_: torch.optim.lr_scheduler.CosineAnnealingLR
    _partial_: true
    T_max: ${...max_epochs}    # annealed over the whole budget
  n_previews: 8                # validation images in each reconstruction preview PNG
max_epochs: 20                 # the epoch budget (the Trainer runs exactly this many)
batch_size: 16                 # images per batch
val_fraction: 0.1              # seeded share of the train images held out for validation loss
num_workers: 0                 # DataLoader workers (seeded: the weights do not depend on it)
checkpoint: null               # a folder exported by `train` (holds manifest.json) to use as is, instead of the cache
