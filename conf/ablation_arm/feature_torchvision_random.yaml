# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with feature=torchvision only — a resnet18 cut at layer2 with seeded random weights (no pretrained weights exist offline): a control.
defaults:
  - override /feature: torchvision
feature:
  weights: random            # no download: a seeded random init
