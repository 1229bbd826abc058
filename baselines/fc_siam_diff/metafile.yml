Collections:
- Name: fc_siam_diff
  Metadata:
    Training Data: the benchmark's train pairs (format 1.3; change masks)
    Architecture: FC-Siam-diff (4-stage U-Net encoder shared by both images, 16-32-64-128
      channels, skips fused by |e(t0) - e(t1)|, 1.35 M parameters) at 120 x 160; sigmoid
      change probability resized to the query; min over the Y references
  Paper:
    Title: Fully Convolutional Siamese Networks for Change Detection
    URL: https://arxiv.org/abs/1810.08462
  README: baselines/fc_siam_diff/README.md
Models:
- Name: fc_siam_diff
  In Collection: fc_siam_diff
  Config: conf/experiment/zoo_fc_siam_diff.yaml
  Results: []
