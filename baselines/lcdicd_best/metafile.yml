Collections:
- Name: lcdicd_best
  Metadata:
    Training Data: the benchmark's train images (place_net on grid5 crops across sessions; proposal_net on the object boxes)
    Architecture: grid5 + proposal_net detector boxes, place_net features, NBNN, max rank fusion, min pooling
  Paper:
    Title: Simultaneous Detection of Loop-Closures and Changed Objects
    URL: https://arxiv.org/abs/1902.09822
  README: baselines/lcdicd_best/README.md
Models:
- Name: lcdicd_best
  Method: lcdicd
  In Collection: lcdicd_best
  Config: conf/experiment/zoo_lcdicd_best.yaml
