# pixel_diff after registering the reference to the query (ORB + RANSAC homography, ECC fallback); uncovered pixels get uncovered_loc.
_target_: lcdicd_zoo.models.differencing.detector.PixelDiffDetector
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
sigma: 1.0                   # Gaussian smoothing sigma in query pixels (picked on data.generator.seed=1)
normalize: true              # standardise each image per channel over the covered pixels before differencing
registration: ${registration}  # how the reference is registered (conf/registration/homography.yaml); a failure = unaligned, counted
uncovered_loc: 0.0           # LoC of query pixels the warped reference does not cover: 0 = no evidence of change (the lowest a difference can be)
batched: false               # true: compare the query with all its references in one call (batched kernels, within float32 rounding; docs/architecture.md §6.10); false: per pair, bit for bit as before
