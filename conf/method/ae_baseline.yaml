# The paper's benchmark method: k-means-clustered AEs, LoC = reconstruction error (the model's settings under ae_baseline.*).
_target_: lcdicd_zoo.models.ae_baseline.detector.AEBaselineDetector
model: ${ae_baseline}        # k, variant, descriptor, each cluster AE and its budget (conf/model/ae_baseline.yaml)
selection: auto              # auto | gt_reference (paper's Table A; needs eval.setting=gt_viewpoint) | nearest_centroid
