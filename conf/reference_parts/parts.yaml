# Reference-side parts for LCD-ICD (docs/architecture.md §6.15): each hypothesis's own proposals (the run's
# proposal method on the map image, cached beside the map features), brought into the query's frame by a
# homography from the matched parts and ranked like query parts; the per-hypothesis fusion path.
#   python -m lcdicd_zoo eval methods=[lcdicd] +reference_parts=parts
#   python -m lcdicd_zoo eval methods=[lcdicd] +reference_parts=parts eval.setting=gt_viewpoint
_target_: lcdicd_zoo.retrieval.reference_parts.ReferenceParts
alignment: parts             # parts: RANSAC homography from the corners of mutually nearest part boxes | identity
top: null                    # hypotheses given reference parts, best first (null: all Y)
min_matches: 4               # mutual nearest-neighbour part pairs needed to estimate a homography (else identity, logged)
ransac_px: 10.0              # RANSAC reprojection threshold on the box corners (query pixels)
max_area_ratio: 2.0          # accepted homographies map the image to a convex quadrilateral of area within [1/r, r] of it
min_side: 1.0                # a warped box clipped to the query with a side below this (px) is dropped
