# Per-pixel difference to the reference: per-image colour standardisation, Gaussian smoothing, channel L2 (unaligned).
_target_: lcdicd_zoo.models.differencing.detector.PixelDiffDetector
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
sigma: 1.0                   # Gaussian smoothing sigma in query pixels (0 = none; picked on data.generator.seed=1)
normalize: true              # standardise each image per channel (mean / std) before differencing
registration: null           # none: the reference as it is (method aligned_diff registers it first)
uncovered_loc: 0.0           # LoC of query pixels a warped reference does not cover (with a registration only)
batched: false               # true: compare the query with all its references in one call (batched kernels, within float32 rounding; docs/architecture.md §6.10); false: per pair, bit for bit as before
