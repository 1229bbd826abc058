# Ablation: CombSUM (Fox and Shaw) of min-max normalised ranks, LoC = -sum of (N - r) / (N - 1) over the OPRs covering a pixel.
_target_: lcdicd_zoo.fusion.rank_fusion.CombSUMFusion   # (boxes, ranks (Y, n), H, W, worst_rank=N) -> (Y, H, W) LoC = -fused score
