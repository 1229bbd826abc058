# @package _global_
# Zoo card baselines/pca_kmeans: Celik's PCA-k-means on the difference image on the default synthetic
# benchmark, simultaneous setting (references by LCD-ICD's retrieval).
#   python -m lcdicd_zoo eval +experiment=zoo_pca_kmeans
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE)
  # the retrieval, named here so that it is this card's own (README, "Baselines zoo"): the paper's
  # generic-AE NBNN over grid5 in the dense index, as before (not yet re-chosen on seed 1)
  - override /proposal: grid5
  - override /feature: generic_ae
  - override /index: dense

methods: [pca_kmeans]              # this card's method alone
