# Ablation: inverse square rank (Mourao et al.), LoC = -|J| x sum of 1 / r^2 over the |J| OPRs covering a pixel.
_target_: lcdicd_zoo.fusion.rank_fusion.ISRFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC = -fused score
