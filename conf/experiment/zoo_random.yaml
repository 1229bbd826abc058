# @package _global_
# Zoo card baselines/random: the floor of every table on the default synthetic benchmark.
#   python -m lcdicd_zoo eval +experiment=zoo_random
defaults:
  - override /data: synthetic

methods: [random]
