# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with pooling=top1 only — hypothesis pooling top1 (conf/pooling/top1.yaml).
defaults:
  - override /pooling: top1

