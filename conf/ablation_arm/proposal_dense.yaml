# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with proposal=dense only — multi-scale sliding windows plus grid5.
defaults:
  - override /proposal: dense

