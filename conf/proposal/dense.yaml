# Multi-scale sliding windows plus grid5: every window size moved by its stride over the image (fractions of each side).
_target_: lcdicd_zoo.proposals.dense.DenseProposals   # callable (width, height) -> (6 + windows, 4) XYXY boxes, box 0 = full image
sizes: [0.25, 0.5]           # window width / height as fractions of the image's (the image's aspect)
strides: [0.125, 0.25]       # one per size: the step between window corners, fraction of the side (7x7 + 3x3 windows)
