# Ablation: highest rank of the OPRs covering a pixel (a pixel is as changed as its worst-matching box).
_target_: lcdicd_zoo.fusion.rank_fusion.MaxFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC on the rank scale
