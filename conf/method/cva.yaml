# Change vector analysis: the magnitude of the colour change vector, divided by its Otsu threshold (1 = the automatic boundary).
_target_: lcdicd_zoo.models.differencing.detector.CVADetector
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
normalize: true              # standardise each image per channel before the change vector
bins: 256                    # histogram bins of Otsu's threshold
registration: ${registration}  # register the reference first (conf/registration/; picked on data.generator.seed=1); null = unaligned
uncovered_loc: 0.0           # LoC of query pixels the warped reference does not cover: 0 = no evidence of change
batched: false               # true: compare the query with all its references in one call (batched kernels, within float32 rounding; docs/architecture.md §6.10); false: per pair, bit for bit as before
