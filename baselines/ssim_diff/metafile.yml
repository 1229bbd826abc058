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
    Hardware: 2 x Intel(R) Xeon(R) Processor
    Run time (s): 221.2
    Prepare time (s): 0.03
    Predict time (ms/query): 847.72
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
      top-5% cov>=50%: 11.3445
      top-5% cov>=25%: 23.3193
      top-10% cov>=50%: 21.0084
      top-10% cov>=25%: 37.605
      top-15% cov>=50%: 28.9916
      top-15% cov>=25%: 47.2689
      top-20% cov>=50%: 36.9748
      top-20% cov>=25%: 56.9328
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5787
      pixel AP: 0.1248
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
      top-10% cov>=25%: 49.7899
      top-15% cov>=50%: 35.5042
      top-15% cov>=25%: 71.2185
      top-20% cov>=50%: 57.1429
      top-20% cov>=25%: 88.8655
      pixel AUROC: 0.7591
      pixel AP: 0.1981
