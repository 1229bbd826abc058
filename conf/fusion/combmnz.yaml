# Ablation: CombMNZ, CombSUM times the number |J| of OPRs covering a pixel, LoC = -|J| x sum of (N - r) / (N - 1).
_target_: lcdicd_zoo.fusion.rank_fusion.CombMNZFusion   # (boxes, ranks (Y, n), H, W, worst_rank=N) -> (Y, H, W) LoC = -fused score
