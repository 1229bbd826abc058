# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with feature=colour_hist only — training-free colour histograms.
defaults:
  - override /feature: colour_hist

