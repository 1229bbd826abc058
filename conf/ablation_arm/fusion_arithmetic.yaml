# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=arithmetic only — rank fusion rule arithmetic (conf/fusion/arithmetic.yaml).
defaults:
  - override /fusion: arithmetic

