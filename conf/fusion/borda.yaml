# Ablation: Borda count, LoC = -sum of (N - r + 1) points over the OPRs covering a pixel (N = the rank-list length).
_target_: lcdicd_zoo.fusion.rank_fusion.BordaFusion   # (boxes, ranks (Y, n), H, W, worst_rank=N) -> (Y, H, W) LoC = -fused score
