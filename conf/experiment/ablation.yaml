# @package _global_
# Designed ablation of LCD-ICD, stage 1: one factor at a time from the paper's configuration
# (proposal=grid5, feature=generic_ae, fusion=harmonic, pooling=min). Each arm (conf/ablation_arm/)
# changes exactly one axis to one of its options; `paper` changes none. At the end the
# ComparisonCallback writes ablation.md / ablation.csv into the sweep folder (one row per arm: top-X
# at both thresholds, LCD R@1 / R@5, pixel AUROC, ms per query, training minutes).
#   python -m lcdicd_zoo eval +experiment=ablation data.generator.seed=1   # choose on another world
#   python -m lcdicd_zoo eval +experiment=ablation                          # report on the default one
# Stage 2 (+experiment=ablation_best) crosses the best two options per axis, chosen on seed 1 with
#   <seed-1 stage-1 sweep folder>/ablation_best.txt (written at the end of stage 1)
# Trained components (generic AE, bow vocabulary) are trained once per benchmark and cached.
defaults:
  - override /data: synthetic
  - override /index: exact   # bit-identical to index=dense (docs/architecture.md §6.13), faster with many parts

methods: [lcdicd]

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      # every file in conf/ablation_arm/, listed (tests/test_sweeps.py checks none is missing)
      +ablation_arm: paper,feature_bow,feature_colour_hist,feature_hog,feature_place_net,feature_thumbnail,feature_torchvision_random,fusion_arithmetic,fusion_borda,fusion_combmnz,fusion_combsum,fusion_geometric,fusion_harmonic_cells,fusion_isr,fusion_max,fusion_max_cells,fusion_median,fusion_min,fusion_rrf,pooling_mean,pooling_score_weighted,pooling_top1,proposal_dense,proposal_detector,proposal_full,proposal_gt_oracle,proposal_regions
  sweep:
    subdir: ${hydra.job.num}  # one folder per arm (its config is in metrics.json)
  callbacks:
    comparison:
      _target_: lcdicd_zoo.evaluation.reports.sweeps.ComparisonCallback
      method: lcdicd
      best: 2    # write ablation_best.txt: the best two options per axis (the stage-2 choice)
