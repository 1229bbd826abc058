Collections:
- Name: ae_kmeans
  Metadata:
    Training Data: the benchmark's map reference images (k-means clusters)
    Architecture: k convolutional AEs (128-64-32-16), per-pixel reconstruction error
  Paper:
    Title: Simultaneous Detection of Loop-Closures and Changed Objects
    URL: https://arxiv.org/abs/1902.09822
  README: baselines/ae_kmeans/README.md
Models:
- Name: ae_baseline
  In Collection: ae_kmeans
  Config: conf/experiment/zoo_ae_kmeans.yaml
