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
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 74.9
    Prepare time (s): 0.06
    Predict time (ms/query): 265.56
    Command: python -m lcdicd_zoo leaderboard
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
      top-5% cov>=50%: 6.7227
      top-5% cov>=25%: 20.7983
      top-10% cov>=50%: 17.0168
      top-10% cov>=25%: 35.9244
      top-15% cov>=50%: 25.4202
      top-15% cov>=25%: 46.6387
      top-20% cov>=50%: 35.2941
      top-20% cov>=25%: 56.7227
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5517
      pixel AP: 0.1279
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
