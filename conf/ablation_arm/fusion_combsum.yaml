# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=combsum only — rank fusion rule combsum (conf/fusion/combsum.yaml).
defaults:
  - override /fusion: combsum

