Collections:
- Name: sanity
  Metadata:
    Training Data: none (reads the ground-truth boxes)
  README: baselines/oracle/README.md
Models:
- Name: oracle
  In Collection: sanity
  Config: conf/experiment/zoo_oracle.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 4.1
    Prepare time (s): 0.0
    Predict time (ms/query): 0.54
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
      top-5% cov>=50%: 42.6471
      top-5% cov>=25%: 96.2185
      top-10% cov>=50%: 100.0
      top-10% cov>=25%: 100.0
      top-15% cov>=50%: 100.0
      top-15% cov>=25%: 100.0
      top-20% cov>=50%: 100.0
      top-20% cov>=25%: 100.0
      pixel AUROC: 1.0
      pixel AP: 1.0
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 42.6471
      top-5% cov>=25%: 96.2185
      top-10% cov>=50%: 100.0
      top-10% cov>=25%: 100.0
      top-15% cov>=50%: 100.0
      top-15% cov>=25%: 100.0
      top-20% cov>=50%: 100.0
      top-20% cov>=25%: 100.0
      pixel AUROC: 1.0
      pixel AP: 1.0
