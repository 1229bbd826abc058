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
    Run time (s): 404.5
    Prepare time (s): 361.23
    Predict time (ms/query): 143.67
    Command: python -m lcdicd_zoo leaderboard trainer.enable_progress_bar=false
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
      top-5% cov>=50%: 5.042
      top-5% cov>=25%: 15.7563
      top-10% cov>=50%: 14.7059
      top-10% cov>=25%: 27.3109
      top-15% cov>=50%: 19.958
      top-15% cov>=25%: 38.8655
      top-20% cov>=50%: 27.1008
      top-20% cov>=25%: 47.0588
      pixel AUROC: 0.5454
      pixel AP: 0.0998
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
      top-5% cov>=25%: 15.5462
      top-10% cov>=50%: 12.605
      top-10% cov>=25%: 25.6303
      top-15% cov>=50%: 19.958
      top-15% cov>=25%: 34.4538
      top-20% cov>=50%: 25.6303
      top-20% cov>=25%: 44.7479
      pixel AUROC: 0.5355
      pixel AP: 0.0942
