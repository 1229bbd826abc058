# @package _global_
# Table A column "generic, k=10": one set of 10 AEs over all seasons' references.
ae_baseline:
  k: 10                      # k-means clusters
  variant: generic           # one training group over all seasons
