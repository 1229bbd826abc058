# `python -m lcdicd_zoo train model=ae_baseline`: the k-means clustered AE baseline (settings under ae_baseline.*).
name: ae_baseline
