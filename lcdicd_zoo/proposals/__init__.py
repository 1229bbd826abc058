"""Object-proposal regions (OPRs): image size -> (n, 4) XYXY boxes, box 0 the full image.

A proposal method is a frozen dataclass (its fields are its config; :func:`lcdicd_zoo.configs.fingerprint`
keys the map-feature cache on them) plus a ``conf/proposal/<name>.yaml`` pointing at it.
"""

from lcdicd_zoo.proposals.grid import FullImageProposals, Grid5Proposals, crop_boxes

__all__ = ["FullImageProposals", "Grid5Proposals", "crop_boxes"]
