Collections:
- Name: cva
  Metadata:
    Training Data: none
    Architecture: homography registration, then the magnitude of the standardised
      colour change vector divided by its Otsu threshold, min over the Y references
  README: baselines/cva/README.md
Models:
- Name: cva
  In Collection: cva
  Config: conf/experiment/zoo_cva.yaml
