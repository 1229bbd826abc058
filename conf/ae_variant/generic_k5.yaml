# @package _global_
# Table A column "generic, k=5": one set of 5 AEs over all seasons' references.
ae_baseline:
  k: 5                      # k-means clusters
  variant: generic           # one training group over all seasons
