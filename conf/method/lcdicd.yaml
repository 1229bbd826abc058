# The paper's method: LCD (NBNN over bags of OPR features) reused as ICD (per-part ranks, fused, pooled).
# Components are config groups: index=dense|exact|faiss_* proposal=grid5|full|dense|regions|gt feature=generic_ae|thumbnail|hog|colour_hist|bow|torchvision fusion=harmonic|arithmetic|... pooling=min|mean|score_weighted|top1
_target_: lcdicd_zoo.models.lcdicd.detector.LCDICDDetector
proposal: ${proposal}        # OPRs of an image (conf/proposal/)
feature: ${feature}          # crops -> vectors (conf/feature/)
fusion: ${fusion}            # OPR ranks -> pixel LoC per hypothesis (conf/fusion/)
pooling: ${pooling}          # LoC over the Y hypotheses -> one map (conf/pooling/)
n_hypotheses: ${eval.n_hypotheses}  # Y (paper: 10); in eval.setting=gt_viewpoint the GT alone
w_full: 1.0                  # NBNN weight of the full-image part
w_opr: 0.05                  # NBNN weight of each other part (paper: 1/20 of the full image's, for grid5's 5 OPRs)
opr_weighting: paper_total   # other part counts: paper_total (each w_opr * 5/(n-1): the OPRs' total stays 5 * w_opr) | per_part (each w_opr); same for grid5
squared: false               # NBNN on squared L2 (Boiman et al.) instead of the paper's plain L2
reference_parts: ${oc.select:reference_parts,null}  # null (the paper's): query parts only; +reference_parts=parts adds each hypothesis's own (conf/reference_parts/)
index: ${index}              # how the map is searched (conf/index/: dense, exact, faiss_flat, faiss_ivf, faiss_ivfpq, faiss_hnsw)
batch_images: 16             # map images encoded per forward pass (all their crops at once)
cache_features: true         # cache the map's features on disk under cache_dir (keyed by benchmark, feature and proposal)
progress: ${eval.progress}   # progress bar while encoding the map
