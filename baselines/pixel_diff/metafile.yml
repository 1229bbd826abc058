Collections:
- Name: pixel_diff
  Metadata:
    Training Data: none
    Architecture: per-image colour standardisation, Gaussian smoothing, channel L2
      of the difference
  README: baselines/pixel_diff/README.md
Models:
- Name: pixel_diff
  In Collection: pixel_diff
  Config: conf/experiment/zoo_pixel_diff.yaml
