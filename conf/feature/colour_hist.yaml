# Training-free feature: a colour histogram of each crop (HSV / opponent / RGB, joint or per channel, soft or hard bins).
_target_: lcdicd_zoo.features.colour_hist.ColourHistogram
size: [32, 32]               # (h, w) crops are resized to (the pixels that vote)
space: hsv                   # hsv (hue circular) | opponent (O1, O2, O3) | rgb
bins: [8, 4, 4]              # bins per channel, in the space's channel order
mode: joint                  # joint: one histogram over bin triples (product of bins) | per_channel: the channel histograms concatenated (sum of bins)
binning: soft                # soft: the two nearest bin centres share each vote linearly | hard: one bin per value
norm: l2                     # l2: unit L2 norm | l1: sums to 1
