# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=rrf only — rank fusion rule rrf (conf/fusion/rrf.yaml).
defaults:
  - override /fusion: rrf

