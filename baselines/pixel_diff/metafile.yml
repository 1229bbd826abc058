Collections:
- Name: pixel_diff
  Metadata:
    Training Data: none
    Architecture: per-image colour standardisation, Gaussian smoothing (sigma 1),
      channel L2 of the difference, min over the Y references
  README: baselines/pixel_diff/README.md
Models:
- Name: pixel_diff
  In Collection: pixel_diff
  Config: conf/experiment/zoo_pixel_diff.yaml
