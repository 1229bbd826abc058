# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=min only — rank fusion rule min (conf/fusion/min.yaml).
defaults:
  - override /fusion: min

