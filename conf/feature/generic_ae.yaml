# The paper's feature: the generic AE's bottleneck of each OPR crop (the AE's settings under generic_ae.*).
_target_: lcdicd_zoo.features.generic_ae.GenericAEFeature
model: ${generic_ae}         # the AE (conf/model/generic_ae.yaml): its module.net.input_size is the crop size
normalize: true              # L2-normalise each feature (the paper does not say; unit norm makes NBNN scale-free)
map_layers: [2]              # feature_map (feature_diff, patch_knn): encoder stages whose activations form the dense map (1-based; several are concatenated)
