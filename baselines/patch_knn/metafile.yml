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
    Hardware: 2 x AMD EPYC
    Run time (s): 152.9
    Prepare time (s): 42.38
    Predict time (ms/query): 152.65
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
      top-5% cov>=50%: 12.8151
      top-5% cov>=25%: 19.5378
      top-10% cov>=50%: 22.2689
      top-10% cov>=25%: 32.7731
      top-15% cov>=50%: 31.0924
      top-15% cov>=25%: 43.6975
      top-20% cov>=50%: 39.4958
      top-20% cov>=25%: 53.1513
      pixel AUROC: 0.585
      pixel AP: 0.131
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 12.8151
      top-5% cov>=25%: 19.5378
      top-10% cov>=50%: 22.2689
      top-10% cov>=25%: 32.7731
      top-15% cov>=50%: 31.0924
      top-15% cov>=25%: 43.6975
      top-20% cov>=50%: 39.4958
      top-20% cov>=25%: 53.1513
      pixel AUROC: 0.585
      pixel AP: 0.131
