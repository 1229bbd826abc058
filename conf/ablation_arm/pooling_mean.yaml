# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with pooling=mean only — hypothesis pooling mean (conf/pooling/mean.yaml).
defaults:
  - override /pooling: mean

