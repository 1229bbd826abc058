Collections:
- Name: siam_resnet
  Metadata:
    Training Data: the benchmark's train pairs (format 1.3; change masks)
    Architecture: ResNet-18 cut after layer3 (random init), both images through it,
      per-scale |f(t0) - f(t1)|, a light bilinear decoder (64 channels) at 120 x 160;
      sigmoid change probability resized to the query; min over the Y references
  README: baselines/siam_resnet/README.md
Models:
- Name: siam_resnet
  In Collection: siam_resnet
  Config: conf/experiment/zoo_siam_resnet.yaml
  Results: []
