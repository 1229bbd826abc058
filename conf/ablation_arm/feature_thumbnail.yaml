# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with feature=thumbnail only — training-free resized RGB pixels.
defaults:
  - override /feature: thumbnail

