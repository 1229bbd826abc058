"""Classical differencing baselines: pixel and aligned difference, SSIM, CVA, PCA-k-means."""
