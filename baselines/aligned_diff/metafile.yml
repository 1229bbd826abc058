Collections:
- Name: aligned_diff
  Metadata:
    Training Data: none
    Architecture: ORB + RANSAC homography (ECC refinement, ECC fallback), then pixel_diff
      (sigma 1); uncovered pixels LoC 0; min over the Y references
  README: baselines/aligned_diff/README.md
Models:
- Name: aligned_diff
  In Collection: aligned_diff
  Config: conf/experiment/zoo_aligned_diff.yaml
