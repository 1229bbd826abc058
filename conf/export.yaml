# Export a trained model (or any feature extractor) as ONNX files with their pre- and post-processing inside, checked against torch.
#   python -m lcdicd_zoo export model=generic_ae out=/tmp/onnx          # the paper's feature: image + boxes -> features
#   python -m lcdicd_zoo export model=ae_baseline out=/tmp/onnx         # one LoC graph per cluster AE
#   python -m lcdicd_zoo export model=place_net out=/tmp/onnx          # the learned place feature: image + boxes -> features
#   python -m lcdicd_zoo export model=fc_siam_diff out=/tmp/onnx       # a siamese network: reference + query -> change probability (fc_siam_conc, siam_resnet alike)
#   python -m lcdicd_zoo export feature=thumbnail out=/tmp/onnx         # any feature/ option, trained or not
# The model is the one eval uses for the same data and <model>.* overrides (found in the cache, else trained).
defaults:
  - common                   # seed, cache_dir, cache_on_mismatch, output_dir, hydra run / sweep folders
  - data: synthetic          # the benchmark the model was trained on; its images are the parity samples
  - trainer: default         # Lightning Trainer, when the model must be trained first
  - model@generic_ae: generic_ae   # generic_ae.* (the generic AE, also what feature=generic_ae uses)
  - model@bow_vocab: bow_vocab     # bow_vocab.* (feature=bow's vocabulary; feature=bow itself is refused: OpenCV keypoints)
  - model@place_net: place_net     # place_net.* (feature=place_net's network; model=place_net exports the same graph)
  - model@proposal_net: proposal_net  # proposal_net.* (proposal=detector's network, for the parity samples' boxes)
  - model: generic_ae        # which model/ option to export (its settings land under <name>.*)
  - proposal: grid5          # the boxes of the feature graphs' parity samples (proposal=detector: its network loaded or trained first)
  - feature: null            # set (feature=<name>) to export that feature extractor instead of the model
  - _self_

out: ???                     # the folder the ONNX files and manifest.json are written to (required; created)
export:
  train_missing: true        # train the model now when the cache has none for this data and config (as eval)
  n_samples: 8               # benchmark images (query images, evenly spread) the ONNX outputs are checked on
  opset: 17                  # ONNX opset (16 or later: roi_align with aligned boxes)
  atol: 1.0e-4               # largest absolute difference allowed between onnxruntime and torch outputs

hydra:
  job:
    name: export
