# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with proposal=regions only — training-free MSER object-like regions plus grid5.
defaults:
  - override /proposal: regions

