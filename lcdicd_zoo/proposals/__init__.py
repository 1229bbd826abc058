"""Object-proposal regions (OPRs): image size -> (n, 4) XYXY boxes, box 0 the full image (DESIGN §3.1)."""

from lcdicd_zoo.proposals.grid import FullImageProposals, Grid5Proposals, crop_boxes
from lcdicd_zoo.proposals.registry import PROPOSALS, list_proposals

__all__ = ["PROPOSALS", "FullImageProposals", "Grid5Proposals", "crop_boxes", "list_proposals"]
