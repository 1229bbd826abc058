# @package proposal_net
# The object-proposal network of proposal=detector: a small class-agnostic CenterNet (heat map + box size) trained from scratch on the train images' object boxes (else the train pairs' change boxes).
#   python -m lcdicd_zoo train model=proposal_net [proposal_net.max_epochs=60]
_target_: lcdicd_zoo.models.proposal_net.trainable.ProposalNetTrainable
_recursive_: false             # module stays a config: each fit builds a fresh, seeded network
name: proposal_net             # this file's name: the model cache folder and `train model=proposal_net`
module:                        # the LightningModule trained (lightning_model.ProposalNet)
  _target_: lcdicd_zoo.models.proposal_net.lightning_model.ProposalNet
  net:                         # the plain nn.Module (torch_model.ObjectnessNet)
    _target_: lcdicd_zoo.models.proposal_net.torch_model.ObjectnessNet
    channels: [16, 32, 64, 96] # encoder channels, one stride-2 stage each; the heads sit at stride 4
    head_channels: 32          # channels of the top-down path and the heads' input
    input_size: [128, 160]     # (H, W) images are resized to (the default preset: 240x320, halved; 128 for divisibility); divisible by 2**len(channels)
  optimizer:                   # called with the network's parameters
    _target_: torch.optim.Adam
    _partial_: true
    lr: 0.002                  # learning rate
    weight_decay: 0.0001       # L2 weight decay
  scheduler:                   # stepped once per epoch; null for a constant learning rate
    _target_: torch.optim.lr_scheduler.CosineAnnealingLR
    _partial_: true
    T_max: ${...max_epochs}    # annealed over the whole budget
  size_weight: 0.1             # weight of the log-size L1 loss against the heat map's focal loss (CenterNet's)
max_epochs: 30                 # the epoch budget (the Trainer runs exactly this many)
batch_size: 8                  # images per batch
val_fraction: 0.1              # seeded share of the train images held out for the validation loss
flip: true                     # mirror each training sample left-right with probability 1/2 (seeded)
checkpoint: null               # a folder exported by `train model=proposal_net` (holds manifest.json) to use as is, instead of the cache
