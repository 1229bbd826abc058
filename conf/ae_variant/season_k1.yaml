# @package _global_
# Table A column "season-specific, k=1": 1 AEs per reference season (the query uses its reference's season).
ae_baseline:
  k: 1                      # k-means clusters per season
  variant: season_specific   # one training group per reference season
