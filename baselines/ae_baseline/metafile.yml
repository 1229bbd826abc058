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
    Hardware: 2 x AMD EPYC
    Run time (s): 12.5
    Prepare time (s): 0.18
    Predict time (ms/query): 19.51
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
      top-5% cov>=50%: 5.2521
      top-5% cov>=25%: 15.5462
      top-10% cov>=50%: 14.7059
      top-10% cov>=25%: 26.8908
      top-15% cov>=50%: 19.958
      top-15% cov>=25%: 38.6555
      top-20% cov>=50%: 26.6807
      top-20% cov>=25%: 47.6891
      pixel AUROC: 0.5458
      pixel AP: 0.0999
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 5.2521
      top-5% cov>=25%: 15.3361
      top-10% cov>=50%: 12.605
      top-10% cov>=25%: 25.4202
      top-15% cov>=50%: 19.5378
      top-15% cov>=25%: 34.6639
      top-20% cov>=50%: 26.6807
      top-20% cov>=25%: 44.1176
      pixel AUROC: 0.5355
      pixel AP: 0.0941
