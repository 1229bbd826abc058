# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with feature=place_net only — a small CNN trained by metric learning on the train role's proposal crops.
defaults:
  - override /feature: place_net
