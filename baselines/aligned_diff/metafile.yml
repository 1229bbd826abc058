Collections:
- Name: aligned_diff
  Metadata:
    Training Data: none
    Architecture: ORB + RANSAC homography (ECC refinement, ECC fallback), then pixel_diff
      (sigma 1); uncovered pixels LoC 0; min over the Y references
  README: baselines/aligned_diff/README.md
Models:
- Name: aligned_diff
  In Collection: aligned_diff
  Config: conf/experiment/zoo_aligned_diff.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 188.1
    Prepare time (s): 0.05
    Predict time (ms/query): 722.88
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
      top-5% cov>=50%: 13.4454
      top-5% cov>=25%: 28.7815
      top-10% cov>=50%: 23.5294
      top-10% cov>=25%: 40.3361
      top-15% cov>=50%: 32.563
      top-15% cov>=25%: 50.0
      top-20% cov>=50%: 37.8151
      top-20% cov>=25%: 56.5126
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5477
      pixel AP: 0.1277
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 15.7563
      top-5% cov>=25%: 39.2857
      top-10% cov>=50%: 34.8739
      top-10% cov>=25%: 59.4538
      top-15% cov>=50%: 51.0504
      top-15% cov>=25%: 77.3109
      top-20% cov>=50%: 65.3361
      top-20% cov>=25%: 88.4454
      pixel AUROC: 0.6802
      pixel AP: 0.2041
