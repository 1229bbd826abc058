# Train a model of the zoo on a benchmark; the result is exported to the model cache, where eval finds it.
#   python -m lcdicd_zoo train model=generic_ae                       # the generic AE (train images)
#   python -m lcdicd_zoo train model=ae_baseline ae_baseline.k=10     # the k-means clustered AE baseline (map)
#   python -m lcdicd_zoo train model=generic_ae generic_ae.max_epochs=2 trainer.accelerator=gpu
#   python -m lcdicd_zoo train model=bow_vocab                        # feature=bow's visual vocabulary (train images, k-means)
#   python -m lcdicd_zoo train model=proposal_net                     # proposal=detector's network (train images' object boxes)
#   python -m lcdicd_zoo train model=place_net                        # feature=place_net's network (train images' crops, metric learning)
#   python -m lcdicd_zoo train model=fc_siam_diff                     # method=fc_siam_diff's network (train pairs' change masks); fc_siam_conc, siam_resnet alike
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - data: synthetic          # the benchmark whose train (generic AE) or map (baseline) images are used
  - trainer: default         # Lightning Trainer settings
  - model@generic_ae: generic_ae  # generic_ae.*: also what the ae_baseline's generic_ae descriptor uses
  - model: generic_ae        # which model/ option this run trains (its settings land under <name>.*)
  - proposal: grid5          # the boxes place_net learns from (place_net.proposal: ${proposal}, as in eval)
  - _self_

hydra:
  job:
    name: train
