# Ablation: arithmetic mean of the ranks of the OPRs covering a pixel (high ranks weigh more than in eq. 1).
_target_: lcdicd_zoo.fusion.rank_fusion.ArithmeticFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC
