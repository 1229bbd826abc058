# @package siam_resnet
# A siamese encoder-decoder on a torchvision ResNet-18 (cut after layer<stage>; weights random, a local state dict or torchvision's), its stem's and stages' features fused per scale, a light decoder, trained on the train pairs' change masks.
#   python -m lcdicd_zoo train model=siam_resnet [siam_resnet.max_epochs=10]
# max_epochs=12 is the one budget tried on data.generator.seed=1 (fc_siam_diff, gt_viewpoint: 69.6 / 78.8 % top-20 %); input_size and the augmentation are first choices, not tuned (tune on seed 1 only).
_target_: lcdicd_zoo.models.siamese.trainable.SiameseTrainable
_recursive_: false             # module stays a config: each fit builds a fresh, seeded network
name: siam_resnet               # this file's name: the model cache folder, `train model=siam_resnet` and method=siam_resnet
input_size: [120, 160]         # (h, w) every pair is resized to, in training and prediction (half the default preset's 240 x 320)
module:                        # the LightningModule trained (lightning_model.SiameseModule)
  _target_: lcdicd_zoo.models.siamese.lightning_model.SiameseModule
  net:                         # the plain nn.Module (torch_model.SiameseResNet)
    _target_: lcdicd_zoo.models.siamese.torch_model.SiameseResNet
    fusion: diff               # diff: |f_ref - f_query| per scale | conc: both concatenated
    stage: 3                   # the ResNet-18 is cut after layer<stage> (1-4): deeper = wider context, more compute
    decoder_channels: 64       # width of each decoder stage (bilinear 2x up, fused skip concatenated, 3x3 conv, BN, ReLU)
    weights: random            # random (seeded) | /path/to/resnet18_state_dict.pt | DEFAULT (torchvision's ImageNet weights: internet or the hub cache)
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
checkpoint: null               # a folder exported by `train model=siam_resnet` (holds manifest.json) to use as is, instead of the cache
