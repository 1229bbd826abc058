Collections:
- Name: pca_kmeans
  Metadata:
    Training Data: none (per-image PCA and k-means)
    Architecture: homography registration, then PCA of 9 x 9 blocks of the CVA difference
      image, 2-means on projected neighbourhoods, soft score, min over the Y references
  Paper:
    Title: Unsupervised Change Detection in Satellite Images Using Principal Component
      Analysis and k-Means Clustering
  README: baselines/pca_kmeans/README.md
Models:
- Name: pca_kmeans
  In Collection: pca_kmeans
  Config: conf/experiment/zoo_pca_kmeans.yaml
  Metadata:
    Hardware: 2 x AMD EPYC
    Run time (s): 559.7
    Prepare time (s): 0.03
    Predict time (ms/query): 2139.3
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
      top-5% cov>=25%: 23.7395
      top-10% cov>=50%: 21.4286
      top-10% cov>=25%: 34.6639
      top-15% cov>=50%: 27.3109
      top-15% cov>=25%: 45.7983
      top-20% cov>=50%: 35.2941
      top-20% cov>=25%: 53.3613
      LCD recall@1: 9.1667
      LCD recall@5: 17.0833
      LCD recall@10: 24.1667
      pixel AUROC: 0.5658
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
      top-5% cov>=50%: 2.3109
      top-5% cov>=25%: 14.916
      top-10% cov>=50%: 15.9664
      top-10% cov>=25%: 50.4202
      top-15% cov>=50%: 38.4454
      top-15% cov>=25%: 76.4706
      top-20% cov>=50%: 67.437
      top-20% cov>=25%: 88.8655
      pixel AUROC: 0.7288
      pixel AP: 0.1805
