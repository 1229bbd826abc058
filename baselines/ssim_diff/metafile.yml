Collections:
- Name: ssim_diff
  Metadata:
    Training Data: none
    Architecture: homography registration, then 1 - SSIM (Gaussian window sigma 1.5,
      11 x 11, C1 = (0.01 L)^2, C2 = (0.03 L)^2), mean over RGB, min over the Y references
  Paper:
    Title: 'Image Quality Assessment: From Error Visibility to Structural Similarity'
    URL: https://doi.org/10.1109/TIP.2003.819861
  README: baselines/ssim_diff/README.md
Models:
- Name: ssim_diff
  In Collection: ssim_diff
  Config: conf/experiment/zoo_ssim_diff.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 168.1
    Prepare time (s): 0.03
    Predict time (ms/query): 637.06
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
      top-5% cov>=50%: 10.9244
      top-5% cov>=25%: 23.1092
      top-10% cov>=50%: 21.0084
      top-10% cov>=25%: 37.605
      top-15% cov>=50%: 28.7815
      top-15% cov>=25%: 46.8487
      top-20% cov>=50%: 37.1849
      top-20% cov>=25%: 57.1429
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.579
      pixel AP: 0.1252
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      db_size: 100
      n_hypotheses: 10
      cell_px: 10
      mode: coverage
    Metrics:
      top-5% cov>=50%: 4.2017
      top-5% cov>=25%: 20.7983
      top-10% cov>=50%: 15.9664
      top-10% cov>=25%: 49.5798
      top-15% cov>=50%: 35.7143
      top-15% cov>=25%: 71.2185
      top-20% cov>=50%: 57.1429
      top-20% cov>=25%: 88.8655
      pixel AUROC: 0.7591
      pixel AP: 0.1981
