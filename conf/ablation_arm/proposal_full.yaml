# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with proposal=full only — the whole image as the only part (no localisation: a floor).
defaults:
  - override /proposal: full

