Collections:
- Name: cva
  Metadata:
    Training Data: none
    Architecture: homography registration, then the magnitude of the standardised
      colour change vector divided by its Otsu threshold, min over the Y references
  README: baselines/cva/README.md
Models:
- Name: cva
  In Collection: cva
  Config: conf/experiment/zoo_cva.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 138.1
    Prepare time (s): 0.03
    Predict time (ms/query): 526.95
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
      top-5% cov>=50%: 12.395
      top-5% cov>=25%: 26.4706
      top-10% cov>=50%: 21.2185
      top-10% cov>=25%: 39.0756
      top-15% cov>=50%: 30.2521
      top-15% cov>=25%: 49.1597
      top-20% cov>=50%: 36.9748
      top-20% cov>=25%: 56.3025
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5454
      pixel AP: 0.126
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 18.2773
      top-5% cov>=25%: 42.8571
      top-10% cov>=50%: 33.8235
      top-10% cov>=25%: 62.8151
      top-15% cov>=50%: 50.4202
      top-15% cov>=25%: 77.521
      top-20% cov>=50%: 63.4454
      top-20% cov>=25%: 86.5546
      pixel AUROC: 0.6772
      pixel AP: 0.2081
