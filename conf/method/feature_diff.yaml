# Distance between dense feature maps of query and reference (any backbone with a feature map), upsampled to the query.
defaults:
  - /feature@backbone: generic_ae  # method.feature_diff.backbone: any feature/ option with a feature map (feature@method.feature_diff.backbone=torchvision)
  - _self_

_target_: lcdicd_zoo.models.feature_diff.detector.FeatureDiffDetector
retrieval: ${retrieval}      # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}          # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
normalize: true              # L2-normalise each location's feature vector before the distance
registration: ${registration}  # register the reference first (conf/registration/; picked on data.generator.seed=1); null = unaligned
uncovered_loc: 0.0           # LoC of query pixels the warped reference does not cover: 0 = no evidence of change
