# @package _global_
# Zoo card baselines/ssim_diff: one minus local SSIM against the reference on the default synthetic benchmark,
# simultaneous setting (references by LCD-ICD's retrieval).
#   python -m lcdicd_zoo eval +experiment=zoo_ssim_diff
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE)

methods: [ssim_diff]               # this card's method alone
