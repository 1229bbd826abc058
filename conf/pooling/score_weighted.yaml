# Ablation: pixel-wise mean of the Y hypotheses' LoC weighted by a softmax of -(NBNN distance) / temperature.
_target_: lcdicd_zoo.fusion.pooling.ScoreWeightedPooling   # (Y, H, W) LoC, (Y,) NBNN scores -> (H, W)
temperature: 0.1                                           # in NBNN distance units (> 0): small -> top1, large -> mean
