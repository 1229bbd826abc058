# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=isr only — rank fusion rule isr (conf/fusion/isr.yaml).
defaults:
  - override /fusion: isr

