# ORB (500 keypoints) + MAGSAC++ homography without ECC refinement, ECC from the identity only as the fallback: ~3x faster than homography.
# A registration that fails leaves the reference unaligned (logged, counted in metrics.json).
_target_: lcdicd_zoo.models.reference.registration.HomographyRegistration
features: orb                # orb | sift | akaze (OpenCV 4 only) | none (ECC alone)
max_features: 500            # keypoints per image: a quarter of homography's 2000 (matching is quadratic in them)
ratio: 0.8                   # Lowe's ratio test on the two nearest descriptors
ransac_px: 3.0               # reprojection threshold in pixels
min_inliers: 15              # fewer inliers = the feature path failed
estimator: magsac            # USAC MAGSAC++ (cv2.USAC_MAGSAC): fewer iterations than RANSAC at the same threshold
max_iters: 2000              # estimator iterations at most
ecc: true                    # ECC (homography motion from the identity) when the feature path fails
ecc_iterations: 50           # ECC iteration budget
ecc_eps: 1.0e-4              # ECC stops when the correlation improves less than this
ecc_min_correlation: 0.5     # ECC results below this correlation count as failed
max_area_ratio: 2.0          # plausible homography: the warped image's area within [1/r, r] of the original, convex
refine: false                # no ECC refinement of an accepted feature homography (homography.yaml refines: ~20 ms per pair)
max_refine_px: 8.0           # (unused without refine)
ecc_scale: 0.5               # the ECC fallback runs at this fraction of the resolution
