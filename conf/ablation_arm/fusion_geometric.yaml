# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=geometric only — rank fusion rule geometric (conf/fusion/geometric.yaml).
defaults:
  - override /fusion: geometric

