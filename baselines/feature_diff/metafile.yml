Collections:
- Name: feature_diff
  Metadata:
    Training Data: the benchmark's train images (generic AE)
    Architecture: homography registration, then generic-AE encoder stage-2 maps of
      query and reference, per-location L2 of unit vectors, bilinear upsampling, min
      over the Y references
  README: baselines/feature_diff/README.md
Models:
- Name: feature_diff
  In Collection: feature_diff
  Config: conf/experiment/zoo_feature_diff.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 142.7
    Prepare time (s): 0.05
    Predict time (ms/query): 539.95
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
      top-5% cov>=50%: 6.9328
      top-5% cov>=25%: 16.3866
      top-10% cov>=50%: 12.8151
      top-10% cov>=25%: 28.3613
      top-15% cov>=50%: 20.7983
      top-15% cov>=25%: 38.2353
      top-20% cov>=50%: 27.521
      top-20% cov>=25%: 46.2185
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5452
      pixel AP: 0.1101
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 3.7815
      top-5% cov>=25%: 12.395
      top-10% cov>=50%: 10.7143
      top-10% cov>=25%: 28.3613
      top-15% cov>=50%: 20.3782
      top-15% cov>=25%: 43.4874
      top-20% cov>=50%: 29.8319
      top-20% cov>=25%: 52.9412
      pixel AUROC: 0.5705
      pixel AP: 0.0996
