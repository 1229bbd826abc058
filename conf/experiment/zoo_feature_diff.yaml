# @package _global_
# Zoo card baselines/feature_diff: the distance between generic-AE encoder maps of query and reference on the
# default synthetic benchmark, simultaneous setting (references by LCD-ICD's retrieval).
#   python -m lcdicd_zoo eval +experiment=zoo_feature_diff
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE)
  - override /registration: fast   # ORB 500 + MAGSAC++, no ECC refinement (issue 22: SLAM frame rate); registration=homography for the card's earlier numbers

methods: [feature_diff]            # this card's method alone
