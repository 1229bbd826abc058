# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with pooling=score_weighted only — hypothesis pooling score_weighted (conf/pooling/score_weighted.yaml).
defaults:
  - override /pooling: score_weighted

