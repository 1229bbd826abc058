# @package fc_siam_conc
# FC-Siam-conc (Daudt et al. 2018): a siamese U-Net trained from scratch on the train pairs' change masks, its skip features fused by concatenation.
#   python -m lcdicd_zoo train model=fc_siam_conc [fc_siam_conc.max_epochs=10]
# The architecture is the paper's. max_epochs=12 is the one budget tried on data.generator.seed=1 (fc_siam_diff, gt_viewpoint: 69.6 / 78.8 % top-20 %); input_size and the augmentation are first choices, not tuned (tune on seed 1 only).
_target_: lcdicd_zoo.models.siamese.trainable.SiameseTrainable
_recursive_: false             # module stays a config: each fit builds a fresh, seeded network
name: fc_siam_conc               # this file's name: the model cache folder, `train model=fc_siam_conc` and method=fc_siam_conc
input_size: [120, 160]         # (h, w) every pair is resized to, in training and prediction (half the default preset's 240 x 320)
module:                        # the LightningModule trained (lightning_model.SiameseModule)
  _target_: lcdicd_zoo.models.siamese.lightning_model.SiameseModule
  net:                         # the plain nn.Module (torch_model.FCSiam)
    _target_: lcdicd_zoo.models.siamese.torch_model.FCSiam
    fusion: conc                 # diff: |skip_ref - skip_query| (FC-Siam-diff) | conc: both concatenated (FC-Siam-conc)
    channels: [16, 32, 64, 128]  # the encoder stages' widths (the paper's)
    depths: [2, 2, 3, 3]       # 3x3 convolutions per stage (the paper's)
    dropout: 0.2               # dropout after every hidden convolution (the paper's)
  loss:                        # on the logits against the pair's change mask (loss.ChangeLoss)
    _target_: lcdicd_zoo.models.siamese.loss.ChangeLoss
    bce: 1.0                   # weight of the binary cross-entropy (focal with gamma > 0)
    dice: 1.0                  # weight of the soft Dice loss over the batch
    gamma: 0.0                 # focal exponent: 0 = plain BCE
  optimizer:                   # called with the network's parameters
    _target_: torch.optim.Adam
    _partial_: true
    lr: 0.001                  # learning rate
    weight_decay: 0.0001       # L2 weight decay
  scheduler:                   # stepped once per epoch; null for a constant learning rate
    _target_: torch.optim.lr_scheduler.CosineAnnealingLR
    _partial_: true
    T_max: ${...max_epochs}    # annealed over the whole budget
max_epochs: 12                 # the epoch budget: each epoch draws as many pairs as there are train pairs (12: the budget tried on seed 1)
batch_size: 8                  # pairs per batch
no_change_share: 0.25          # share of each epoch drawn from the pairs without change (balanced sampling)
augment:                       # per pair; null: no augmentation
  brightness: 0.2              # brightness gain 1 +- this, per image
  contrast: 0.2                # contrast gain about the image's mean, per image
  saturation: 0.2              # saturation gain about the grey, per image
  flip: 0.5                    # probability of a joint horizontal flip of both images and the mask
  warp: 0.04                   # a random homography on the reference: each corner moved by up to this share of the side
num_workers: 0                 # DataLoader workers (seeded: the weights do not depend on it)
checkpoint: null               # a folder exported by `train model=fc_siam_conc` (holds manifest.json) to use as is, instead of the cache
