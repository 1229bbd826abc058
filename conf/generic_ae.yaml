# @package generic_ae
# The generic autoencoder (paper §"BoLF Representation"): trained on the benchmark's train images only.
#   python -m lcdicd_zoo train model=generic_ae [generic_ae.max_epochs=30]
# Defaults are sized for the 10-minute CPU budget of the main job; +experiment=paper_sizes restores 256x256.
network:
  channels: [128, 64, 32, 16]  # encoder channels, one stride-2 conv each (paper: 128-64-32-16); decoder mirrors them
  kernel_size: 3               # convolution kernel (odd)
  norm: batch                  # batch | instance | group | none, after each conv but the last decoder layer
  input_size: [128, 128]       # (H, W) images and crops are resized to (paper: 256x256); divisible by 16
optimizer: adam                # adam | adamw | sgd (momentum 0.9)
lr: 0.002                      # learning rate
weight_decay: 0.0              # L2 weight decay
scheduler: cosine              # none | cosine (annealed over max_epochs)
batch_size: 16                 # images per batch
val_fraction: 0.1              # seeded share of the train images held out for validation loss
max_epochs: 20                 # epochs unless trainer.max_epochs is set
num_workers: 0                 # DataLoader workers
n_previews: 8                  # validation images in each reconstruction preview PNG
checkpoint: null               # a model.pt exported by `train` to use as is (null: the cache, or train)
cache_dir: null                # model cache root (null: $LCDICD_ZOO_CACHE or ~/.cache/lcdicd_zoo)
