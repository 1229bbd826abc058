# @package _global_
# Zoo card baselines/ae_baseline: the paper's AE baseline (k = 10 generic, 128x128, thumbnail k-means) on the
# default synthetic benchmark, simultaneous setting (each query served by its nearest centroid's AE).
#   python -m lcdicd_zoo eval +experiment=zoo_ae_baseline
defaults:
  - override /data: synthetic

methods: [ae_baseline]
ae_baseline:
  k: 10
  variant: generic
