# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with feature=hog only — training-free histograms of oriented gradients.
defaults:
  - override /feature: hog

