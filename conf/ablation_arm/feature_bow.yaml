# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with feature=bow only — ORB bag of visual words, vocabulary fit on the train role.
defaults:
  - override /feature: bow

