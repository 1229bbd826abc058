# @package _global_
# Designed ablation of LCD-ICD, stage 2: every combination of the best two options per axis of stage 1,
# chosen on another world (data.generator.seed=1) so that nothing is tuned on the reported queries.
# The options below are the seed-1 stage-1 sweep's ablation_best.txt (by mean top-X over every X and
# both thresholds; the oracle proposal=gt is never chosen):
#   python -m lcdicd_zoo eval +experiment=ablation data.generator.seed=1   # writes ablation_best.txt
#   python -m lcdicd_zoo eval +experiment=ablation_best data.generator.seed=1   # pick the best combination
#   python -m lcdicd_zoo eval +experiment=ablation_best                        # report on the default world
# The configuration chosen from the seed-1 run is the zoo card baselines/lcdicd_best
# (conf/experiment/zoo_lcdicd_best.yaml). Another stage-1 choice: override the lists on the command
# line (ablation_best.txt prints them).
defaults:
  - override /data: synthetic
  - override /index: exact   # bit-identical to index=dense (docs/architecture.md §6.13), faster with many parts

methods: [lcdicd]

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      proposal: detector,regions   # stage 1 on seed 1: best two proposals
      fusion: max,harmonic         # best two fusion rules
      pooling: min,top1            # best two poolings over hypotheses
      feature: place_net,bow       # best two features
  sweep:
    subdir: ${hydra.job.num}  # one folder per combination (its config is in metrics.json)
  callbacks:
    comparison:
      _target_: lcdicd_zoo.evaluation.reports.sweeps.ComparisonCallback
      method: lcdicd
