# Ablation: geometric mean of the ranks of the OPRs covering a pixel, exp(mean log r) (between eq. 1 and the arithmetic mean).
_target_: lcdicd_zoo.fusion.rank_fusion.GeometricFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC on the rank scale
