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
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 419.0
    Prepare time (s): 0.04
    Predict time (ms/query): 1635.82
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
      top-5% cov>=50%: 13.8655
      top-5% cov>=25%: 28.5714
      top-10% cov>=50%: 23.9496
      top-10% cov>=25%: 40.7563
      top-15% cov>=50%: 32.9832
      top-15% cov>=25%: 50.6303
      top-20% cov>=50%: 37.8151
      top-20% cov>=25%: 56.5126
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.548
      pixel AP: 0.127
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
