# Ablation: lowest rank of the OPRs covering a pixel (a pixel is as unchanged as its best-matching box).
_target_: lcdicd_zoo.fusion.rank_fusion.MinFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC on the rank scale
