"""``patch_knn``: PatchCore-style anomaly scoring against a memory bank of patch features."""
