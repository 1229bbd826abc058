# The paper's pixel-wise rank fusion (eq. 1): harmonic mean of the ranks of the OPRs covering a pixel.
_target_: lcdicd_zoo.fusion.rank_fusion.HarmonicFusion   # (boxes, ranks (Y, n), H, W, worst_rank=) -> (Y, H, W) LoC
