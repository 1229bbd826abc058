# Run one change detector on your own images: a LoC heat-map overlay, the float map and changes.json per query.
#   python -m lcdicd_zoo predict query=/photos/today.jpg map=/photos/last_year/
#   python -m lcdicd_zoo predict method=ae_baseline query=/photos/today/ map=/data/my_bench
#   python -m lcdicd_zoo predict query=q.png map=/data/my_bench generic_ae.checkpoint=/models/generic_ae
#   python -m lcdicd_zoo predict +experiment=zoo_lcdicd_best query=q.png map=/data/my_bench   # any zoo card's method and config
defaults:
  - data: null               # set only by a zoo card's experiment (+experiment=zoo_<card>); predict's map is map=
  - common                   # seed, cache_dir, output_dir, hydra run / sweep folders
  - trainer: default         # Lightning Trainer for models that must be trained first
  - model@generic_ae: generic_ae     # generic_ae.*, as in eval and train (same cache entries)
  - model@ae_baseline: ae_baseline   # ae_baseline.*
  - model@bow_vocab: bow_vocab       # bow_vocab.* (feature=bow's vocabulary)
  - model@proposal_net: proposal_net # proposal_net.* (proposal=detector's network)
  - model@place_net: place_net       # place_net.* (feature=place_net's network)
  - model@fc_siam_diff: fc_siam_diff # fc_siam_diff.* (method=fc_siam_diff's network; on your own map: fc_siam_diff.checkpoint=<exported folder>)
  - model@fc_siam_conc: fc_siam_conc # fc_siam_conc.*
  - model@siam_resnet: siam_resnet   # siam_resnet.*
  - proposal: grid5          # LCD-ICD's components, as in eval
  - feature: generic_ae
  - fusion: harmonic
  - pooling: min
  - index: dense             # how LCD-ICD searches the map (index/), as in eval
  - retrieval: lcd           # the reference-based baselines' retrieval step, as in eval
  - registration: homography # aligned_diff's registration, as in eval
  - method: lcdicd           # the detector: method=lcdicd | ae_baseline | random (conf/method/; not oracle: it needs annotations)
  - _self_

methods: null                # set by a zoo card's experiment: its method (the first) is the one run, unless method= names another
query: ???                   # an image file or a folder of images (png, jpg, bmp, tif, webp; grey, RGBA, 16-bit, EXIF-rotated are read)
map: ???                     # a folder of images (the map; also what a missing model trains on) or a format-v1 benchmark folder

predict:
  tau: 0.5                   # change boxes: connected components of LoC >= lo + tau (hi - lo), [lo, hi] the LoC range over this run's queries
  threshold: null            # an absolute LoC threshold instead of tau (the method's own scale)

eval:                        # the eval.* keys the method configs read
  n_hypotheses: 10           # Y: viewpoint hypotheses of a retrieving method
  progress: true             # progress bars while encoding the map
  device: cpu                # cpu | cuda
  train_missing: true        # train a model missing from the cache (false: fail and name the train command)

hydra:
  job:
    name: predict
