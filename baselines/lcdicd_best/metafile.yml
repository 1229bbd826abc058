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
    Hardware: 2 x AMD EPYC
    Run time (s): 19.8
    Prepare time (s): 0.06
    Predict time (ms/query): 31.16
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
      top-5% cov>=50%: 9.0336
      top-5% cov>=25%: 15.3361
      top-10% cov>=50%: 17.437
      top-10% cov>=25%: 29.2017
      top-15% cov>=50%: 28.5714
      top-15% cov>=25%: 44.1176
      top-20% cov>=50%: 37.1849
      top-20% cov>=25%: 52.7311
      LCD recall@1: 49.1667
      LCD recall@5: 77.9167
      LCD recall@10: 85.8333
      pixel AUROC: 0.6474
      pixel AP: 0.1285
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
      top-5% cov>=25%: 11.7647
      top-10% cov>=50%: 18.0672
      top-10% cov>=25%: 25.6303
      top-15% cov>=50%: 27.7311
      top-15% cov>=25%: 35.7143
      top-20% cov>=50%: 34.8739
      top-20% cov>=25%: 43.0672
      pixel AUROC: 0.6499
      pixel AP: 0.1348
