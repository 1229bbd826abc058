# @package _global_
# The paper's Table A: top-X accuracy of the AE baseline for k in {1, 5, 10, 15} (generic) and
# k in {1, 10} (season-specific), with GT viewpoints (each query served by its GT reference's cluster).
#   python -m lcdicd_zoo eval +experiment=paper_table_a
# Runs as a Hydra multirun (one job per column, trained first if missing); at the end the
# TableACallback writes table_a.md / table_a.csv into the sweep folder from the jobs' metrics.json.
# Quick check: python -m lcdicd_zoo eval +experiment=paper_table_a data=synthetic_tiny eval.db_size=all ae_baseline.budget.epochs=1
defaults:
  - override /data: synthetic

methods: [ae_baseline]
eval:
  setting: gt_viewpoint      # Table A assumes the GT viewpoint is known
method:
  ae_baseline:
    selection: gt_reference  # the GT reference's cluster serves the query (paper's Table A setting)

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +ae_variant: generic_k1,generic_k5,generic_k10,generic_k15,season_k1,season_k10
  sweep:
    subdir: ${hydra.job.num}  # one folder per column (its config is in metrics.json)
  callbacks:
    table_a:
      _target_: lcdicd_zoo.evaluation.reports.sweeps.TableACallback
