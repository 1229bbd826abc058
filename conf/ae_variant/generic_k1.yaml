# @package _global_
# Table A column "generic, k=1": one set of 1 AEs over all seasons' references.
ae_baseline:
  k: 1                      # k-means clusters
  variant: generic           # one training group over all seasons
