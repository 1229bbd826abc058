Collections:
- Name: sanity
  Metadata:
    Training Data: none (reads the ground-truth boxes)
  README: baselines/oracle/README.md
Models:
- Name: oracle
  In Collection: sanity
  Config: conf/experiment/zoo_oracle.yaml
