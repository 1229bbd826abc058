Collections:
- Name: fc_siam_conc
  Metadata:
    Training Data: the benchmark's train pairs (format 1.3; change masks)
    Architecture: FC-Siam-conc (4-stage U-Net encoder shared by both images, 16-32-64-128
      channels, skips fused by concatenation, 1.55 M parameters) at 120 x 160; sigmoid
      change probability resized to the query; min over the Y references
  Paper:
    Title: Fully Convolutional Siamese Networks for Change Detection
    URL: https://arxiv.org/abs/1810.08462
  README: baselines/fc_siam_conc/README.md
Models:
- Name: fc_siam_conc
  In Collection: fc_siam_conc
  Config: conf/experiment/zoo_fc_siam_conc.yaml
  Results: []
