Collections:
- Name: feature_diff
  Metadata:
    Training Data: the benchmark's train images (generic AE)
    Architecture: homography registration, then generic-AE encoder stage-2 maps of
      query and reference, per-location L2 of unit vectors, bilinear upsampling, min
      over the Y references
  README: baselines/feature_diff/README.md
Models:
- Name: feature_diff
  In Collection: feature_diff
  Config: conf/experiment/zoo_feature_diff.yaml
