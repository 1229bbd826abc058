# One minus local SSIM (Wang et al. 2004: Gaussian window sigma 1.5, 11x11, C1 = (0.01 L)^2, C2 = (0.03 L)^2) against the reference.
_target_: lcdicd_zoo.models.differencing.detector.SSIMDiffDetector
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
sigma: 1.5                   # Gaussian window sigma (Wang et al.: 1.5)
radius: 5                    # window radius: 11 x 11 (Wang et al.)
registration: ${registration}  # register the reference first (conf/registration/; picked on data.generator.seed=1); null = unaligned
uncovered_loc: 0.0           # LoC of query pixels the warped reference does not cover: 0 = no evidence of change
batched: false               # true: compare the query with all its references in one call (batched kernels, within float32 rounding; docs/architecture.md §6.10); false: per pair, bit for bit as before
