# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=median only — rank fusion rule median (conf/fusion/median.yaml).
defaults:
  - override /fusion: median

