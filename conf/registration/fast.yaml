# ORB (500 keypoints) + MAGSAC++ homography, no ECC at all: about 4 ms a pair against 30-70 ms for homography (ECC from the identity dominates on wrong-place pairs).
# A registration that fails leaves the reference unaligned (logged, counted in metrics.json).
_target_: lcdicd_zoo.registration.homography.HomographyRegistration
features: orb                # orb | sift | akaze (OpenCV 4 only) | none (ECC alone)
max_features: 500            # keypoints per image: a quarter of homography's 2000 (matching is quadratic in them)
ratio: 0.8                   # Lowe's ratio test on the two nearest descriptors
ransac_px: 3.0               # reprojection threshold in pixels
min_inliers: 15              # fewer inliers = the feature path failed
estimator: magsac            # USAC MAGSAC++ (cv2.USAC_MAGSAC): fewer iterations than RANSAC at the same threshold
max_iters: 2000              # estimator iterations at most
ecc: false                   # no ECC fallback: a pair the features cannot register is compared unaligned (homography.yaml tries ECC from the identity, ~40 ms a wrong-place pair)
ecc_iterations: 50           # (unused without ecc)
ecc_eps: 1.0e-4              # ECC stops when the correlation improves less than this
ecc_min_correlation: 0.5     # ECC results below this correlation count as failed
max_area_ratio: 2.0          # plausible homography: the warped image's area within [1/r, r] of the original, convex
refine: false                # no ECC refinement of an accepted feature homography (homography.yaml refines: ~20 ms a pair)
max_refine_px: 8.0           # (unused without refine)
ecc_scale: 0.5               # the ECC fallback runs at this fraction of the resolution
