# One global descriptor per image: the nearest map images by the run's feature of the full image (NBNN with one part).
_target_: lcdicd_zoo.retrieval.reference.ReferenceRetrieval
proposal:                    # the full image as the only part: one descriptor per image
  _target_: lcdicd_zoo.proposals.grid.FullImageProposals
feature: ${feature}          # full image -> vector (conf/feature/)
n_hypotheses: ${eval.n_hypotheses}  # Y hypotheses returned, best first
top: ${eval.n_hypotheses}    # the best `top` hypotheses are compared with the query and their maps pooled (1 = top-1; default all Y, picked on data.generator.seed=1)
w_full: 1.0                  # the full image's weight (the only part, so the score is its L2 distance)
w_opr: 0.05                  # unused: there are no other parts
squared: false               # squared L2 instead of L2 (same order)
distance: exact              # exact (torch.cdist) | mm (one matmul, faster, rounding error)
batch_images: 16             # map images encoded per forward pass
cache_features: true         # cache the map's global descriptors on disk
progress: ${eval.progress}   # progress bar while encoding the map
