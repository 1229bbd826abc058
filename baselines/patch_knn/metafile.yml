Collections:
- Name: patch_knn
  Metadata:
    Training Data: the benchmark's train images (generic AE); the bank from the map
      images
    Architecture: coreset memory bank (8192) of the map's generic-AE stage-1 patches
      (3 x 3 aggregated), nearest-patch L2, sigma-4 smoothing
  Paper:
    Title: Towards Total Recall in Industrial Anomaly Detection
    URL: https://arxiv.org/abs/2106.08265
  README: baselines/patch_knn/README.md
Models:
- Name: patch_knn
  In Collection: patch_knn
  Config: conf/experiment/zoo_patch_knn.yaml
