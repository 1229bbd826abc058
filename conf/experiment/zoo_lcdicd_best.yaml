# @package _global_
# Zoo card baselines/lcdicd_best: the best LCD-ICD configuration of the designed ablation, chosen on
# another world (stage 2 on data.generator.seed=1, by mean top-X over every X and both thresholds) and
# reported here on the default synthetic benchmark, simultaneous setting (N = 100, Y = 10).
#   python -m lcdicd_zoo eval +experiment=zoo_lcdicd_best
# Trains what it uses on the benchmark's train role when the cache has none: place_net (the feature,
# learning from grid5 crops: chosen on seed 1 over the detector's own crops) and proposal_net (the
# detector's network).
defaults:
  - override /data: synthetic
  - override /proposal: detector
  - override /feature: place_net
  - override /fusion: max
  - override /pooling: min
  - override /index: exact   # bit-identical to index=dense (docs/architecture.md §6.13), faster with many parts

methods: [lcdicd]

place_net:
  # the crops place_net learns from: grid5's, not the run's detector boxes (seed 1: mean top-X 35.2 and
  # LCD R@1 49.2, against 33.7 and 37.5 with the detector's own crops); one string, so that it replaces
  # conf/model/place_net.yaml's ${proposal} instead of merging into the detector's config
  proposal: "${oc.create:{_target_: lcdicd_zoo.proposals.grid.Grid5Proposals}}"
