# @package _global_
# The paper's sizes instead of the CPU-budget defaults: NCLT-like data (about 3,000 map images), the
# generic AE at 256x256 (4096-d features), the AE baseline at 128x128, and longer training. Hours on a
# CPU; meant for a GPU:
#   python -m lcdicd_zoo eval +experiment=paper_sizes trainer.accelerator=gpu eval.device=cuda
defaults:
  - override /data: synthetic_paper

generic_ae:
  module:
    net:
      input_size: [256, 256] # paper: every image resized to 256x256 before the AE
  max_epochs: 50             # the defaults (20) are sized for the 10-minute CPU budget
ae_baseline:
  k: 10                      # paper's Table B setting
  variant: generic
  module:
    net:
      input_size: [128, 128] # paper: 128x128
  budget:
    kind: epochs             # the paper's: passes over each cluster
    epochs: 50               # the defaults are sized for the main job's CPU budget
  init: scratch              # the paper's: every cluster AE from a fresh network
