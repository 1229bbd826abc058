# @package _global_
# Zoo card baselines/siam_resnet: a siamese ResNet-18 encoder-decoder trained on the train pairs (format 1.3), on the default
# synthetic benchmark, simultaneous setting (references by LCD-ICD's retrieval, shared with every card).
#   python -m lcdicd_zoo eval +experiment=zoo_siam_resnet
# Trains the network on the benchmark's train pairs first when the model cache has none (conf/model/siam_resnet.yaml).
defaults:
  - override /data: synthetic      # the default synthetic benchmark
  - override /retrieval: lcd       # references found by LCD-ICD's NBNN (grid5, generic AE), as for the other reference-based cards

methods: [siam_resnet]            # this card's method alone
