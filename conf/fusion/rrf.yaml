# Ablation: reciprocal rank fusion (Cormack et al. 2009), LoC = -sum of 1 / (k + r) over the OPRs covering a pixel.
_target_: lcdicd_zoo.fusion.rank_fusion.RRFFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC = -fused score
k: 60                                               # rank offset (Cormack et al.'s 60): larger k flattens the gap between rank 1 and lower ranks
