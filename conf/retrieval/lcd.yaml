# LCD-ICD's own retrieval for the reference-based baselines: NBNN over the run's proposals and feature, the Y best map images.
# With the run's proposal and feature (grid5, generic_ae by default) its hypotheses are exactly method.lcdicd's.
_target_: lcdicd_zoo.retrieval.reference.ReferenceRetrieval
proposal: ${proposal}        # parts of each image (conf/proposal/), as method.lcdicd
feature: ${feature}          # crops -> vectors (conf/feature/), as method.lcdicd; the map's features are cached and shared with it
n_hypotheses: ${eval.n_hypotheses}  # Y hypotheses returned (all are scored for LCD recall; the method compares its best `top`)
top: ${eval.n_hypotheses}    # the best `top` hypotheses are compared with the query and their maps pooled (1 = top-1; default all Y, picked on data.generator.seed=1)
w_full: 1.0                  # NBNN weight of the full-image part (as method.lcdicd)
w_opr: 0.05                  # NBNN weight of each other part (as method.lcdicd: 1/20)
opr_weighting: paper_total   # how w_opr generalises to other part counts (as method.lcdicd): paper_total | per_part
squared: false               # NBNN on squared L2 instead of plain L2 (as method.lcdicd)
distance: exact              # exact (torch.cdist) | mm (one matmul, faster, rounding error)
batch_images: 16             # map images encoded per forward pass
cache_features: true         # cache the map's features on disk (the same cache entry as method.lcdicd's)
progress: ${eval.progress}   # progress bar while encoding the map
