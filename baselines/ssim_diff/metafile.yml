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
