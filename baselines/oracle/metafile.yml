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
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 11.0
    Prepare time (s): 0.0
    Predict time (ms/query): 3.77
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
