"""Object-proposal regions (OPRs): an image -> (n, 4) XYXY boxes, box 0 the full image, n per image.

A proposal method is a frozen dataclass (its fields are its config; :func:`lcdicd_zoo.store.keys.fingerprint`
keys the map-feature cache on them) plus a ``conf/proposal/<name>.yaml`` pointing at it; callers get
boxes through :func:`proposal_boxes` (docs/architecture.md §6.1).
"""

from lcdicd_zoo.proposals.base import (
    SizeProposals,
    prepare_proposal,
    proposal_boxes,
    reads_ground_truth,
    reads_image,
)
from lcdicd_zoo.proposals.dense import DenseProposals
from lcdicd_zoo.proposals.grid import FullImageProposals, Grid5Proposals, crop_boxes
from lcdicd_zoo.proposals.gt import GTProposals
from lcdicd_zoo.proposals.regions import RegionProposals

__all__ = [
    "DenseProposals",
    "FullImageProposals",
    "GTProposals",
    "Grid5Proposals",
    "RegionProposals",
    "SizeProposals",
    "crop_boxes",
    "prepare_proposal",
    "proposal_boxes",
    "reads_ground_truth",
    "reads_image",
]
