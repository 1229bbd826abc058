# @package _global_
# Ablation of LCD-ICD: proposal {grid5, full} x fusion {11 rules, conf/fusion/} x pooling {4, conf/pooling/}
# x feature {generic_ae, thumbnail} — 176 jobs on the same benchmark, databases and protocol. At the end
# the ComparisonCallback writes ablation.md / ablation.csv into the sweep folder (rows configurations;
# columns top-X at both thresholds, LCD recall@1, ms per query).
#   python -m lcdicd_zoo eval +experiment=ablation
# The generic AE is trained once (cached) and the map features once per (feature, proposal).
defaults:
  - override /data: synthetic

methods: [lcdicd]

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      proposal: grid5,full
      fusion: harmonic,arithmetic,geometric,min,max,median,rrf,isr,borda,combsum,combmnz
      pooling: min,mean,score_weighted,top1
      feature: generic_ae,thumbnail
  sweep:
    subdir: ${hydra.job.num}  # one folder per configuration (its config is in metrics.json)
  callbacks:
    comparison:
      _target_: lcdicd_zoo.evaluation.sweeps.ComparisonCallback
      method: lcdicd
