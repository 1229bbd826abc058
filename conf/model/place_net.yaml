# @package place_net
# The learned place feature (feature=place_net): a small CNN trained from scratch on the train images' proposal crops with a metric-learning loss (same place and box in another session = positive).
#   python -m lcdicd_zoo train model=place_net [place_net.max_epochs=20 proposal=dense]
# Hyperparameters chosen on data.generator.seed=1 only (never on the default seed 0).
_target_: lcdicd_zoo.models.place_net.trainable.PlaceNetTrainable
_recursive_: false             # module stays a config: each fit builds a fresh, seeded network
name: place_net                # this file's name: the model cache folder and `train model=place_net`
proposal: ${proposal}          # the run's proposal method (proposal/): its boxes of each train place are the crops learned from
module:                        # the LightningModule trained (lightning_model.PlaceNetModule)
  _target_: lcdicd_zoo.models.place_net.lightning_model.PlaceNetModule
  net:                         # the plain nn.Module (torch_model.PlaceNet)
    _target_: lcdicd_zoo.models.place_net.torch_model.PlaceNet
    channels: [16, 32, 64, 128]  # one stage each: a stride-2 and a stride-1 3x3 conv, batch norm, ReLU
    dim: 128                   # the feature's length (a linear projection, then L2 normalisation)
    input_size: [64, 64]       # (h, w) crops are resized to; divisible by 2**len(channels)
    pool: flatten              # flatten: the whole last map (keeps the layout; seed 1: R@1 67.9 % vs 60.0 % with gem) | gem: generalised mean (shift-tolerant)
    p: 3.0                     # pool=gem: its initial exponent (learned)
  loss:                        # pytorch-metric-learning loss on the batch's embeddings and labels
    _target_: pytorch_metric_learning.losses.MultiSimilarityLoss
    alpha: 2.0                 # weight of positive pairs (the library's default)
    beta: 50.0                 # weight of negative pairs (the library's default)
    base: 0.5                  # the similarity margin the pairs are weighed around
  miner:                       # picks each batch's informative pairs first; null: every pair
    _target_: pytorch_metric_learning.miners.MultiSimilarityMiner
    epsilon: 0.1               # keep negatives closer than the hardest positive + epsilon, positives farther than the hardest negative - epsilon
  optimizer:                   # called with the network's parameters
    _target_: torch.optim.Adam
    _partial_: true
    lr: 0.001                  # learning rate
    weight_decay: 0.0001       # L2 weight decay
  scheduler:                   # stepped once per epoch; null for a constant learning rate
    _target_: torch.optim.lr_scheduler.CosineAnnealingLR
    _partial_: true
    T_max: ${...max_epochs}    # annealed over the whole budget
max_epochs: 30                 # the epoch budget: passes over every (place, box) class
batch_classes: 32              # (place, box) classes per batch, each with all its place's sessions (4 in the default preset: 128 crops)
augment:                       # per crop, uniform in [-x, x]; null: no augmentation
  shift: 0.06                  # box centre shift, fraction of the box side (the benchmark's camera jitter: 6 %)
  scale: 0.08                  # box zoom, the sides scaled by up to 1 + scale either way (the benchmark's 8 %)
  brightness: 0.2              # brightness gain 1 +- this
  contrast: 0.2                # contrast gain about the crop's mean
  saturation: 0.2              # saturation gain about the crop's grey
num_workers: 0                 # DataLoader workers (seeded: the weights do not depend on it)
checkpoint: null               # a folder exported by `train model=place_net` (holds manifest.json) to use as is, instead of the cache
