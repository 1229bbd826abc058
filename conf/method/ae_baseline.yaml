# The paper's benchmark method: k-means-clustered AEs, LoC = reconstruction error (settings: ae_baseline.*).
_target_: lcdicd_zoo.models.ae_baseline.detector.AEBaselineDetector
config: ${ae_baseline}       # k, variant, descriptor, network and training (conf/ae_baseline.yaml)
trainer: ${trainer}          # Lightning Trainer used when the model must be trained first
generic_ae: ${generic_ae}    # used when ae_baseline.descriptor.kind=generic_ae
selection: auto              # auto | gt_reference (paper's Table A; needs eval.setting=gt_viewpoint) | nearest_centroid
