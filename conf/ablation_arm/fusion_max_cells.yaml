# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD with fusion=max_cells only — max box fusion sharpened per pixel by the matched parts' per-cell feature distance (conf/fusion/max_cells.yaml).
defaults:
  - override /fusion: max_cells

