# Distance between dense feature maps of query and reference (any backbone with a feature map), upsampled to the query.
_target_: lcdicd_zoo.models.feature_diff.detector.FeatureDiffDetector
backbone: ${backbone}        # the feature map (feature@backbone=generic_ae | torchvision; generic_ae: backbone.map_layers)
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean)
normalize: true              # L2-normalise each location's feature vector before the distance
registration: null           # none: unaligned (set to ${registration} to register the reference first)
uncovered_loc: 0.0           # LoC of uncovered query pixels (with a registration only)
