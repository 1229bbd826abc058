# Celik 2009: PCA of h x h blocks of the difference image, k-means (k = 2) on each pixel's projected neighbourhood, soft score.
_target_: lcdicd_zoo.models.differencing.detector.PCAKMeansDetector
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
block: 9                     # h: block and neighbourhood side in pixels (picked on data.generator.seed=1)
n_components: 3              # S: leading eigenvectors kept
iterations: 30               # k-means (Lloyd) iteration budget
normalize: true              # the difference image is the CVA magnitude of per-channel standardised images
registration: ${registration}  # register the reference first (conf/registration/; picked on data.generator.seed=1); null = unaligned
uncovered_loc: 0.0           # LoC of query pixels the warped reference does not cover: 0 = no evidence of change
batched: false               # true: compare the query with all its references in one call (batched kernels, within float32 rounding; docs/architecture.md §6.10); false: per pair, bit for bit as before
