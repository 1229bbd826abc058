Collections:
- Name: pixel_diff
  Metadata:
    Training Data: none
    Architecture: per-image colour standardisation, Gaussian smoothing (sigma 1),
      channel L2 of the difference, min over the Y references
  README: baselines/pixel_diff/README.md
Models:
- Name: pixel_diff
  In Collection: pixel_diff
  Config: conf/experiment/zoo_pixel_diff.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 25.5
    Prepare time (s): 0.03
    Predict time (ms/query): 82.92
    Command: python -m lcdicd_zoo leaderboard eval.temporal.enabled=true trainer.enable_progress_bar=false
    Packages:
      lcdicd_zoo: 0.1.0
      torch: 2.14.1
      lightning: 2.6.6
  Results:
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: simultaneous
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 6.5126
      top-5% cov>=25%: 20.7983
      top-10% cov>=50%: 17.2269
      top-10% cov>=25%: 35.7143
      top-15% cov>=50%: 25.8403
      top-15% cov>=25%: 46.4286
      top-20% cov>=50%: 35.084
      top-20% cov>=25%: 56.7227
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5515
      pixel AP: 0.128
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 6.0924
      top-5% cov>=25%: 21.2185
      top-10% cov>=50%: 12.8151
      top-10% cov>=25%: 35.084
      top-15% cov>=50%: 18.2773
      top-15% cov>=25%: 45.1681
      top-20% cov>=50%: 27.521
      top-20% cov>=25%: 55.6723
      pixel AUROC: 0.5723
      pixel AP: 0.1135
