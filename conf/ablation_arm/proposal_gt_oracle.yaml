# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with proposal=gt only — the query's annotated boxes plus grid5: an ORACLE that reads the ground truth, a ceiling, never a result.
defaults:
  - override /proposal: gt

