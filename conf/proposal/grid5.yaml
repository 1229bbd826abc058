# The paper's unsupervised proposals: the full image plus five 2/3-size boxes (centre, four corners), 6 OPRs.
_target_: lcdicd_zoo.proposals.grid.Grid5Proposals   # callable (width, height) -> (6, 4) XYXY boxes, box 0 = full image
