# The paper's feature: the generic AE's bottleneck of each OPR crop (settings under generic_ae.*).
_target_: lcdicd_zoo.features.generic_ae.GenericAEFeature
generic_ae: ${generic_ae}    # the AE (conf/generic_ae.yaml): its network.input_size is the crop size
trainer: ${trainer}          # used when the AE must be trained first
normalize: true              # L2-normalise each feature (the paper does not say; unit norm makes NBNN scale-free)
