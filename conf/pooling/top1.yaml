# Ablation: the LoC map of the best hypothesis alone (the lowest NBNN distance; no pooling over the others).
_target_: lcdicd_zoo.fusion.pooling.Top1Pooling   # (Y, H, W) LoC, (Y,) NBNN scores -> (H, W)
