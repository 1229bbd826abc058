Collections:
- Name: fc_siam_diff
  Metadata:
    Training Data: the benchmark's train pairs (format 1.3; change masks)
    Architecture: FC-Siam-diff (4-stage U-Net encoder shared by both images, 16-32-64-128
      channels, skips fused by |e(t0) - e(t1)|, 1.35 M parameters) at 120 x 160; sigmoid
      change probability resized to the query; min over the Y references
  Paper:
    Title: Fully Convolutional Siamese Networks for Change Detection
    URL: https://arxiv.org/abs/1810.08462
  README: baselines/fc_siam_diff/README.md
Models:
- Name: fc_siam_diff
  In Collection: fc_siam_diff
  Config: conf/experiment/zoo_fc_siam_diff.yaml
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
      top-5% cov>=50%: 27.1008
      top-5% cov>=25%: 31.7227
      top-10% cov>=50%: 38.4454
      top-10% cov>=25%: 44.7479
      top-15% cov>=50%: 41.8067
      top-15% cov>=25%: 47.8992
      top-20% cov>=50%: 47.2689
      top-20% cov>=25%: 55.2521
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.8159
      pixel AP: 0.4279
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 31.0924
      top-5% cov>=25%: 39.2857
      top-10% cov>=50%: 48.1092
      top-10% cov>=25%: 55.4622
      top-15% cov>=50%: 61.9748
      top-15% cov>=25%: 69.5378
      top-20% cov>=50%: 67.6471
      top-20% cov>=25%: 76.2605
      pixel AUROC: 0.9089
      pixel AP: 0.6216
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 110.3
    Prepare time (s): 0.08
    Predict time (ms/query): 405.6
    Command: python -m lcdicd_zoo leaderboard eval.temporal.enabled=true trainer.enable_progress_bar=false
    Packages:
      lcdicd_zoo: 0.1.0
      torch: 2.14.1
      lightning: 2.6.6
