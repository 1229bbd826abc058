Collections:
- Name: lcdicd
  Metadata:
    Training Data: the benchmark's train images (generic AE)
    Architecture: grid5 OPRs, generic convolutional AE features, NBNN, harmonic rank
      fusion, min pooling
  Paper:
    Title: Simultaneous Detection of Loop-Closures and Changed Objects
    URL: https://arxiv.org/abs/1902.09822
  README: baselines/lcdicd/README.md
Models:
- Name: lcdicd
  In Collection: lcdicd
  Config: conf/experiment/zoo_lcdicd.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 19.3
    Prepare time (s): 0.04
    Predict time (ms/query): 36.7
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
      top-5% cov>=50%: 5.4622
      top-5% cov>=25%: 7.3529
      top-10% cov>=50%: 11.5546
      top-10% cov>=25%: 15.1261
      top-15% cov>=50%: 18.6975
      top-15% cov>=25%: 23.3193
      top-20% cov>=50%: 26.0504
      top-20% cov>=25%: 30.4622
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5138
      pixel AP: 0.0821
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 4.4118
      top-5% cov>=25%: 4.4118
      top-10% cov>=50%: 7.3529
      top-10% cov>=25%: 7.563
      top-15% cov>=50%: 11.7647
      top-15% cov>=25%: 12.1849
      top-20% cov>=50%: 16.3866
      top-20% cov>=25%: 17.0168
      pixel AUROC: 0.5
      pixel AP: 0.0799
