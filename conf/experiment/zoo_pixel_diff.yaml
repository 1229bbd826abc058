# @package _global_
# Zoo card baselines/pixel_diff: the per-pixel difference to the reference (colour-standardised, smoothed) on
# the default synthetic benchmark, simultaneous setting (references by LCD-ICD's retrieval).
#   python -m lcdicd_zoo eval +experiment=zoo_pixel_diff
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE)
  # the retrieval, named here so that it is this card's own (README, "Baselines zoo"): the paper's
  # generic-AE NBNN over grid5 in the dense index, as before (not yet re-chosen on seed 1)
  - override /proposal: grid5
  - override /feature: generic_ae
  - override /index: dense

methods: [pixel_diff]              # this card's method alone

method:
  pixel_diff:
    batched: true                  # all references in one call (docs/architecture.md §6.10); batched=false for the card's earlier numbers
