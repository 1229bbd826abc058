# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=harmonic_cells only — harmonic box fusion sharpened per pixel by the matched parts' per-cell feature distance (conf/fusion/harmonic_cells.yaml).
defaults:
  - override /fusion: harmonic_cells

