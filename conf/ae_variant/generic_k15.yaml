# @package _global_
# Table A column "generic, k=15": one set of 15 AEs over all seasons' references.
ae_baseline:
  k: 15                      # k-means clusters
  variant: generic           # one training group over all seasons
