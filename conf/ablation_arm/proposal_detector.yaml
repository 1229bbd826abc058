# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with proposal=detector only — proposal_net's class-agnostic object boxes (trained on the train role) plus grid5.
defaults:
  - override /proposal: detector
