# No-parts ablation: the full image as the only OPR (NBNN becomes plain nearest neighbour, LoC is flat).
_target_: lcdicd_zoo.proposals.grid.FullImageProposals   # callable (width, height) -> (1, 4) XYXY box
