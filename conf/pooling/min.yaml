# The paper's hypothesis pooling: pixel-wise minimum over the Y hypotheses' LoC maps (wrong ones raise LoC everywhere).
_target_: lcdicd_zoo.fusion.pooling.MinPooling   # (Y, H, W) LoC, (Y,) NBNN scores (unused) -> (H, W)
