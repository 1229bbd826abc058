# @package _global_
# Zoo card baselines/cva: change vector analysis (magnitude over its Otsu threshold) on the default synthetic
# benchmark, simultaneous setting (references by LCD-ICD's retrieval).
#   python -m lcdicd_zoo eval +experiment=zoo_cva
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE)

methods: [cva]                     # this card's method alone
