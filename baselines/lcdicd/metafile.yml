Collections:
- Name: lcdicd
  Metadata:
    Training Data: the benchmark's train images (generic AE)
    Architecture: grid5 OPRs, generic convolutional AE features, NBNN, harmonic rank fusion, min pooling
  Paper:
    Title: Simultaneous Detection of Loop-Closures and Changed Objects
    URL: https://arxiv.org/abs/1902.09822
  README: baselines/lcdicd/README.md
Models:
- Name: lcdicd
  In Collection: lcdicd
  Config: conf/experiment/zoo_lcdicd.yaml
