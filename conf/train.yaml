# Train a model of the zoo on a benchmark; the result is exported to the model cache, where eval finds it.
#   python -m lcdicd_zoo train model=generic_ae                       # the generic AE (train images)
#   python -m lcdicd_zoo train model=ae_baseline ae_baseline.k=10     # the k-means clustered AE baseline (map)
#   python -m lcdicd_zoo train model=generic_ae trainer.max_epochs=2 trainer.accelerator=gpu
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - data: synthetic          # the benchmark whose train (generic AE) or map (baseline) images are used
  - trainer: default         # Lightning Trainer settings
  - generic_ae               # generic_ae.* (conf/generic_ae.yaml)
  - ae_baseline              # ae_baseline.* (conf/ae_baseline.yaml)
  - model: generic_ae        # which model this run trains: generic_ae | ae_baseline
  - _self_

hydra:
  job:
    name: train
