Collections:
- Name: patch_knn
  Metadata:
    Training Data: the benchmark's train images (generic AE); the bank from the map
      images
    Architecture: coreset memory bank (8192) of the map's generic-AE stage-1 patches
      (3 x 3 aggregated), nearest-patch L2, sigma-4 smoothing
  Paper:
    Title: Towards Total Recall in Industrial Anomaly Detection
    URL: https://arxiv.org/abs/2106.08265
  README: baselines/patch_knn/README.md
Models:
- Name: patch_knn
  In Collection: patch_knn
  Config: conf/experiment/zoo_patch_knn.yaml
  Metadata:
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 255.2
    Prepare time (s): 83.3
    Predict time (ms/query): 415.13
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
      top-5% cov>=50%: 12.605
      top-5% cov>=25%: 19.3277
      top-10% cov>=50%: 22.479
      top-10% cov>=25%: 33.1933
      top-15% cov>=50%: 31.5126
      top-15% cov>=25%: 44.958
      top-20% cov>=50%: 38.4454
      top-20% cov>=25%: 52.7311
      pixel AUROC: 0.5817
      pixel AP: 0.1306
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 12.605
      top-5% cov>=25%: 19.3277
      top-10% cov>=50%: 22.479
      top-10% cov>=25%: 33.1933
      top-15% cov>=50%: 31.5126
      top-15% cov>=25%: 44.958
      top-20% cov>=50%: 38.4454
      top-20% cov>=25%: 52.7311
      pixel AUROC: 0.5817
      pixel AP: 0.1306
