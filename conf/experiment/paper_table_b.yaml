# @package _global_
# The paper's Table B head to head, every setting stated: LCD-ICD (grid5 OPRs, generic-AE features,
# NBNN with w_opr = 1/20, harmonic fusion, min pooling over Y = 10 hypotheses) against the AE baseline
# (k = 10 generic, 128x128), with random and oracle as floor and ceiling; N = 100, 10-px cells,
# coverage >= 50 % / 25 %, top-X in {5, 10, 15, 20} %.
#   python -m lcdicd_zoo eval +experiment=paper_table_b
# Paper-scale data and AE size: add data=synthetic_paper generic_ae.module.net.input_size=[256,256]
defaults:
  - override /data: synthetic
  - override /proposal: grid5
  - override /feature: generic_ae
  - override /fusion: harmonic
  - override /pooling: min

methods: [lcdicd, ae_baseline, random, oracle]
eval:
  setting: simultaneous      # no GT viewpoint: LCD-ICD pools over its own Y hypotheses
  db_size: 100               # N = 100 (GT reference + 99 non-GT map images)
  n_hypotheses: 10           # Y = 10
  cell_px: 10                # 10 x 10 px cells
  fractions: [5, 10, 15, 20]
  thresholds: [0.5, 0.25]
  mode: coverage
method:
  lcdicd:
    w_full: 1.0
    w_opr: 0.05              # 1/20
ae_baseline:
  k: 10
  variant: generic
  module:
    net:
      input_size: [128, 128]
