# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=borda only — rank fusion rule borda (conf/fusion/borda.yaml).
defaults:
  - override /fusion: borda

