# @package _global_
# Zoo card baselines/oracle: the ceiling of every table on the default synthetic benchmark.
#   python -m lcdicd_zoo eval +experiment=zoo_oracle
defaults:
  - override /data: synthetic

methods: [oracle]
