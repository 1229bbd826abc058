# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=max only — rank fusion rule max (conf/fusion/max.yaml).
defaults:
  - override /fusion: max

