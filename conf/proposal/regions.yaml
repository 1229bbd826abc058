# Training-free object-like regions: OpenCV MSER boxes scored by contrast with their surroundings, NMS, top-K, plus grid5.
_target_: lcdicd_zoo.proposals.regions.RegionProposals   # (image) -> (6 + up to top_k, 4) XYXY boxes, box 0 = full image
top_k: 20                    # most region boxes per image (after NMS), best contrast first
delta: 5                     # MSER stability step in grey levels (OpenCV's default)
min_area: 0.002              # smallest region box, fraction of the image area
max_area: 0.25               # largest region box, fraction of the image area
max_aspect: 4.0              # longer side / shorter side at most
nms_iou: 0.5                 # a box overlapping a better one by more IoU than this is dropped (torchvision NMS)
ring: 0.5                    # the surroundings a box is contrasted with: the box grown by this fraction of its size per side
colour: true                 # MSER on each RGB channel as well as on the grey image
