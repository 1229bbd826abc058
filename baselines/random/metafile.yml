Collections:
- Name: sanity
  Metadata:
    Training Data: none
  README: baselines/random/README.md
Models:
- Name: random
  In Collection: sanity
  Config: conf/experiment/zoo_random.yaml
