# Training-free feature: histograms of oriented gradients of each crop (Dalal-Triggs HOG, L2-Hys blocks; skimage's layout).
_target_: lcdicd_zoo.features.hog.HOGFeature
size: [64, 64]               # (h, w) crops are resized to
cell: 8                      # cell side in pixels (cells tile the crop from the top-left)
block: 2                     # block side in cells; blocks step by one cell
bins: 9                      # orientation bins over 180° (or 360° with signed)
signed: false                # true: orientations modulo 360° instead of 180°
interpolation: hard          # hard: one bin per pixel (skimage) | linear: the two nearest bin centres share the vote (OpenCV's orientation half)
clip: 0.2                    # L2-Hys clipping threshold of each normalised block
grey: false                  # true: gradients of the luminance; false: per pixel the colour channel of largest gradient
normalize: true              # unit L2 norm of the whole vector (after the blocks' L2-Hys)
