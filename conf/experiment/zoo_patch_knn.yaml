# @package _global_
# Zoo card baselines/patch_knn: PatchCore-style nearest-patch distance to a coreset bank of the map's generic-AE
# patches on the default synthetic benchmark (no reference is used).
#   python -m lcdicd_zoo eval +experiment=zoo_patch_knn
defaults:
  - override /data: synthetic      # the default synthetic benchmark

methods: [patch_knn]               # this card's method alone
