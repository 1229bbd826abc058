# Ablation: pixel-wise mean over the Y hypotheses' LoC maps (no filtering of wrong hypotheses).
_target_: lcdicd_zoo.fusion.pooling.MeanPooling   # (Y, H, W) LoC, (Y,) NBNN scores (unused) -> (H, W)
