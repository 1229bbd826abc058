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
