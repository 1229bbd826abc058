# @package _global_
# Zoo card baselines/fc_siam_diff: FC-Siam-diff, a siamese U-Net trained on the train pairs (format 1.3), on the default
# synthetic benchmark, simultaneous setting (references by LCD-ICD's retrieval, shared with every card).
#   python -m lcdicd_zoo eval +experiment=zoo_fc_siam_diff
# Trains the network on the benchmark's train pairs first when the model cache has none (conf/model/fc_siam_diff.yaml).
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE), as for the other reference-based cards

methods: [fc_siam_diff]            # this card's method alone
