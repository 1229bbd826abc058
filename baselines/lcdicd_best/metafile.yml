Collections:
- Name: lcdicd_best
  Metadata:
    Training Data: the benchmark's train images (place_net on grid5 crops across sessions;
      proposal_net on the object boxes)
    Architecture: grid5 + proposal_net detector boxes, place_net features, NBNN, max
      rank fusion, min pooling
  Paper:
    Title: Simultaneous Detection of Loop-Closures and Changed Objects
    URL: https://arxiv.org/abs/1902.09822
  README: baselines/lcdicd_best/README.md
Models:
- Name: lcdicd_best
  Method: lcdicd
  In Collection: lcdicd_best
  Config: conf/experiment/zoo_lcdicd_best.yaml
  Metadata:
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 13.6
    Prepare time (s): 0.06
    Predict time (ms/query): 22.3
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
      top-5% cov>=50%: 9.0336
      top-5% cov>=25%: 18.2773
      top-10% cov>=50%: 18.0672
      top-10% cov>=25%: 31.7227
      top-15% cov>=50%: 28.9916
      top-15% cov>=25%: 42.0168
      top-20% cov>=50%: 37.8151
      top-20% cov>=25%: 52.1008
      LCD recall@1: 54.1667
      LCD recall@5: 79.1667
      LCD recall@10: 87.9167
      pixel AUROC: 0.6408
      pixel AP: 0.13
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 6.9328
      top-5% cov>=25%: 14.0756
      top-10% cov>=50%: 14.7059
      top-10% cov>=25%: 25.2101
      top-15% cov>=50%: 24.7899
      top-15% cov>=25%: 36.5546
      top-20% cov>=50%: 33.6134
      top-20% cov>=25%: 46.2185
      pixel AUROC: 0.6439
      pixel AP: 0.1312
