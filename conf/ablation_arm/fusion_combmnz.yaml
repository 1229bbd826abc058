# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=combmnz only — rank fusion rule combmnz (conf/fusion/combmnz.yaml).
defaults:
  - override /fusion: combmnz

