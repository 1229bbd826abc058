Collections:
- Name: sanity
  Metadata:
    Training Data: none
  README: baselines/random/README.md
Models:
- Name: random
  In Collection: sanity
  Config: conf/experiment/zoo_random.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 3.9
    Prepare time (s): 0.0
    Predict time (ms/query): 0.35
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
      top-5% cov>=50%: 0.0
      top-5% cov>=25%: 1.4706
      top-10% cov>=50%: 0.6303
      top-10% cov>=25%: 3.9916
      top-15% cov>=50%: 0.6303
      top-15% cov>=25%: 9.2437
      top-20% cov>=50%: 1.2605
      top-20% cov>=25%: 24.5798
      pixel AUROC: 0.4999
      pixel AP: 0.0806
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 0.0
      top-5% cov>=25%: 1.4706
      top-10% cov>=50%: 0.6303
      top-10% cov>=25%: 3.9916
      top-15% cov>=50%: 0.6303
      top-15% cov>=25%: 9.2437
      top-20% cov>=50%: 1.2605
      top-20% cov>=25%: 24.5798
      pixel AUROC: 0.4999
      pixel AP: 0.0806
