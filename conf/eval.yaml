# Run several change detectors head to head on one benchmark under one protocol (README, "Evaluation").
#   python -m lcdicd_zoo eval                                        # default synthetic benchmark, methods below
#   python -m lcdicd_zoo eval data=synthetic_tiny methods=[random,oracle]
#   python -m lcdicd_zoo eval data=folder data.root=/path/to/benchmark eval.save_loc=true
#   python -m lcdicd_zoo eval eval.mode=iou eval.db_size=all
#   python -m lcdicd_zoo eval eval.protocol=sequential eval.db_size=all index=exact   # SLAM order, latency p50/p95/max
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - data: synthetic          # which benchmark (data/: synthetic, synthetic_tiny, synthetic_paper, folder)
  - trainer: default         # Lightning Trainer for methods that must be trained first
  - model@generic_ae: generic_ae     # generic_ae.* (conf/model/generic_ae.yaml), the same config `train` fits
  - model@ae_baseline: ae_baseline   # ae_baseline.* (conf/model/ae_baseline.yaml)
  - model@bow_vocab: bow_vocab       # bow_vocab.* (conf/model/bow_vocab.yaml): feature=bow's vocabulary, the same config `train model=bow_vocab` fits
  - model@proposal_net: proposal_net # proposal_net.* (conf/model/proposal_net.yaml): proposal=detector's network, the same config `train model=proposal_net` fits
  - model@place_net: place_net       # place_net.* (conf/model/place_net.yaml): feature=place_net's network, the same config `train model=place_net` fits
  - model@fc_siam_diff: fc_siam_diff # fc_siam_diff.* (conf/model/fc_siam_diff.yaml): method=fc_siam_diff's network, the same config `train model=fc_siam_diff` fits
  - model@fc_siam_conc: fc_siam_conc # fc_siam_conc.* (conf/model/fc_siam_conc.yaml): method=fc_siam_conc's network
  - model@siam_resnet: siam_resnet   # siam_resnet.* (conf/model/siam_resnet.yaml): method=siam_resnet's network
  - proposal: grid5          # LCD-ICD components: proposal/ (grid5, full, dense, regions, detector, gt = an oracle)
  - feature: generic_ae      # feature/ (generic_ae, thumbnail, hog, colour_hist, bow, place_net, torchvision)
  - fusion: harmonic         # fusion/ (harmonic, arithmetic, geometric, min, max, median, rrf, isr, borda, combsum, combmnz)
  - pooling: min             # pooling/ (min, mean, score_weighted, top1)
  - retrieval: lcd           # reference-based baselines: how a query's references are found (retrieval/: lcd, global)
  - registration: homography # aligned_diff (and any baseline given registration: ${registration}): registration/
  - index: dense             # index/ (dense: today's cdist matrix; exact: GEMM, same results; faiss_*: approximate)
  - method@method.lcdicd: lcdicd
  - method@method.random: random   # every method that `methods` may name is configured under method.<name>
  - method@method.oracle: oracle
  - method@method.ae_baseline: ae_baseline
  - method@method.pixel_diff: pixel_diff
  - method@method.aligned_diff: aligned_diff
  - method@method.ssim_diff: ssim_diff
  - method@method.cva: cva
  - method@method.pca_kmeans: pca_kmeans
  - method@method.feature_diff: feature_diff
  - method@method.patch_knn: patch_knn
  - method@method.fc_siam_diff: fc_siam_diff  # the siamese networks, trained on the train pairs (format 1.3)
  - method@method.fc_siam_conc: fc_siam_conc
  - method@method.siam_resnet: siam_resnet
  - _self_

methods: [lcdicd, ae_baseline, random, oracle]  # the methods to run, in table order (method.* entries above; `python -m lcdicd_zoo leaderboard` runs every card)
train_data: null             # cross-domain: a benchmark (its folder, or its cache name synthetic/<preset>-<hash>) every learned part the methods use is trained on (or found cached for); data's map and queries are scored. null: in-domain

eval:
  protocol: offline          # offline: per-query databases (the paper); sequential: time order, the map grows session by session (needs db_size=all)
  setting: simultaneous      # simultaneous: methods find their own hypotheses; gt_viewpoint: given the GT reference
  db_size: 100               # N: per-query candidates (the paper's database) = GT reference + N-1 seeded map images of other places; "all" = whole map
  n_hypotheses: 10           # Y: viewpoint hypotheses a retrieving method pools over (paper: 10)
  cell_px: 10                # cell size in pixels; a cell's LoC is the max of its pixels (paper: 10)
  fractions: [5, 10, 15, 20] # top-X [% of all cells of all queries] (paper: 5, 10, 15, 20)
  thresholds: [0.5, 0.25]    # success when coverage (or IoU) >= threshold (paper: 0.5, 0.25)
  mode: coverage             # coverage: area(B ∩ selected)/area(B) (paper); iou: IoU(B, touching selected components)
  recall_at: [1, 5, 10]      # K of the LCD recall@K
  max_queries: null          # evaluate a seeded subset of this many queries (null: all of them)
  pixel_metrics: true        # also pixel AUROC / AP against the GT regions (beyond the paper)
  field:                     # the change-detection field's metrics (README, "Evaluation"); thresholds are fractions tau of each method's label-free LoC range [lo, hi]
    enabled: true            # pixel P / R / F1 / IoU and F1max (global and per-image), AUPRO, box (and mask) AP
    tau: 0.5                 # fixed pixel threshold: changed iff LoC >= lo + tau (hi - lo)
    box_tau: 0.5             # change boxes = connected components of LoC >= lo + box_tau (hi - lo), score = max LoC
    num_bins: 1000           # thresholds (equal-width bin edges of [lo, hi]) tried for F1max and the AUPRO curve
    fpr_limit: 0.3           # AUPRO integrates the per-region overlap up to this false-positive rate (anomalib: 0.3)
    iou_threshold: 0.5       # a change box (or mask) matches an annotation at IoU >= this (AP@0.5)
  temporal:                  # temporal consistency (GeSCF, CVPR 2025): each GT pair swapped, the swapped map warped back (docs/architecture.md §7.1)
    enabled: false           # gt_viewpoint only, methods that compare a query with one given reference; costs one more prediction per query
    top_fraction: 0.2        # each map binarised at its own top fraction of covered pixels for the IoU
  save_loc: false            # write every query's LoC map per method as loc/<method>.npz (key: query image id)
  n_overlays: 6              # LoC heat-map overlays written to overlays/ (evenly spread over the queries)
  loc_memory_mb: 1024        # LoC maps kept in RAM per method before spilling to a temporary folder
  progress: true             # progress bars
  device: cpu                # device handed to methods that compute (cpu | cuda)
  train_missing: true        # methods with artefacts: train what is missing (false: fail and name the train command)
  threads: 0                 # torch and OpenCV threads of the run (0: their defaults, all cores); 1 is often faster beside other processes

hydra:
  job:
    name: eval
