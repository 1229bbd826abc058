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
    Run time (s): 13.3
    Prepare time (s): 0.05
    Predict time (ms/query): 22.12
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
      top-5% cov>=50%: 10.084
      top-5% cov>=25%: 18.2773
      top-10% cov>=50%: 21.2185
      top-10% cov>=25%: 34.0336
      top-15% cov>=50%: 32.1429
      top-15% cov>=25%: 47.479
      top-20% cov>=50%: 41.1765
      top-20% cov>=25%: 57.3529
      LCD recall@1: 46.25
      LCD recall@5: 75.0
      LCD recall@10: 86.25
      pixel AUROC: 0.6519
      pixel AP: 0.1413
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 8.8235
      top-5% cov>=25%: 15.7563
      top-10% cov>=50%: 19.3277
      top-10% cov>=25%: 30.6723
      top-15% cov>=50%: 29.6218
      top-15% cov>=25%: 42.2269
      top-20% cov>=50%: 38.0252
      top-20% cov>=25%: 51.6807
      pixel AUROC: 0.6622
      pixel AP: 0.1484
