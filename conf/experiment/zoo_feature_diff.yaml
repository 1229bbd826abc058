# @package _global_
# Zoo card baselines/feature_diff: the distance between generic-AE encoder maps of query and reference on the
# default synthetic benchmark, simultaneous setting (references by LCD-ICD's retrieval).
#   python -m lcdicd_zoo eval +experiment=zoo_feature_diff
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE)
  # the retrieval, named here so that it is this card's own (README, "Baselines zoo"): the paper's
  # generic-AE NBNN over grid5 in the dense index, as before (not yet re-chosen on seed 1)
  - override /proposal: grid5
  - override /feature: generic_ae
  - override /index: dense

methods: [feature_diff]            # this card's method alone
