Collections:
- Name: ae_baseline
  Metadata:
    Training Data: the benchmark's map reference images (k-means clusters)
    Architecture: k convolutional AEs (128-64-32-16), per-pixel reconstruction error
  Paper:
    Title: Simultaneous Detection of Loop-Closures and Changed Objects
    URL: https://arxiv.org/abs/1902.09822
  README: baselines/ae_baseline/README.md
Models:
- Name: ae_baseline
  In Collection: ae_baseline
  Config: conf/experiment/zoo_ae_baseline.yaml
  Metadata:
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 237.5
    Prepare time (s): 222.11
    Predict time (ms/query): 24.21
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
      top-5% cov>=50%: 7.3529
      top-5% cov>=25%: 17.0168
      top-10% cov>=50%: 15.3361
      top-10% cov>=25%: 31.3025
      top-15% cov>=50%: 21.0084
      top-15% cov>=25%: 39.4958
      top-20% cov>=50%: 25.8403
      top-20% cov>=25%: 46.8487
      pixel AUROC: 0.5404
      pixel AP: 0.1003
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 6.3025
      top-5% cov>=25%: 14.7059
      top-10% cov>=50%: 13.8655
      top-10% cov>=25%: 22.479
      top-15% cov>=50%: 18.2773
      top-15% cov>=25%: 29.6218
      top-20% cov>=50%: 25.2101
      top-20% cov>=25%: 39.2857
      pixel AUROC: 0.5077
      pixel AP: 0.091
