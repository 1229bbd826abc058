# Ablation: median rank of the OPRs covering a pixel (the mean of the two middle ranks for an even count).
_target_: lcdicd_zoo.fusion.rank_fusion.MedianFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC on the rank scale
