# Training-free feature: each crop resized to a small thumbnail, flattened (the extension example).
_target_: lcdicd_zoo.features.thumbnail.ThumbnailFeature
size: [8, 8]                 # (h, w) crops are resized to
grey: false                  # true: one grey channel instead of RGB
zero_mean: true              # subtract each vector's mean (global brightness)
normalize: true              # unit L2 norm (contrast)
