# @package _global_
# Zoo card baselines/lcdicd: the paper's LCD-ICD (grid5, generic AE, NBNN, harmonic fusion, min pooling)
# on the default synthetic benchmark, simultaneous setting (N = 100, Y = 10).
#   python -m lcdicd_zoo eval +experiment=zoo_lcdicd
defaults:
  - override /data: synthetic
  - override /proposal: grid5
  - override /feature: generic_ae
  - override /fusion: harmonic
  - override /pooling: min

methods: [lcdicd]
