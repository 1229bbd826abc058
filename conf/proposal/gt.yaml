# An oracle, not a method: the query's annotated change boxes plus grid5 (reads the ground truth; a ceiling for proposals).
_target_: lcdicd_zoo.proposals.gt.GTProposals   # (image, its annotations) -> (6 + annotations, 4) XYXY boxes; map images (no annotations) get grid5
