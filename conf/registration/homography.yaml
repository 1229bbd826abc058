# Register the reference to the query: ORB features + RANSAC homography, ECC as the fallback (OpenCV).
# A registration that fails leaves the reference unaligned (logged, counted in metrics.json).
_target_: lcdicd_zoo.registration.homography.HomographyRegistration
features: orb                # orb | sift | akaze (OpenCV 4 only) | none (ECC alone)
max_features: 2000           # keypoints per image (orb, sift)
ratio: 0.8                   # Lowe's ratio test on the two nearest descriptors
ransac_px: 3.0               # RANSAC reprojection threshold in pixels
min_inliers: 15              # fewer RANSAC inliers = the feature path failed
ecc: true                    # try ECC (homography motion from the identity) when the feature path fails
ecc_iterations: 50           # ECC iteration budget
ecc_eps: 1.0e-4              # ECC stops when the correlation improves less than this
ecc_min_correlation: 0.5     # ECC results below this correlation count as failed
max_area_ratio: 2.0          # plausible homography: the warped image's area within [1/r, r] of the original, convex
refine: true                 # refine an accepted feature homography with ECC started from it (sub-pixel; kept only if it converges)
max_refine_px: 8.0           # a refinement that moves a corner farther than this is discarded (divergence guard)
ecc_scale: 0.5               # ECC (refinement and fallback) runs at this fraction of the resolution: ~4x faster, sub-pixel still
estimator: ransac            # robust estimator of the feature homography: ransac (cv2.RANSAC) | magsac (USAC MAGSAC++)
max_iters: 2000              # estimator iterations at most (OpenCV's default)
