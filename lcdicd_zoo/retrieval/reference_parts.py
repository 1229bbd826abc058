"""Reference-side parts for LCD-ICD (``method.lcdicd.reference_parts``, docs/architecture.md §6.15).

A query's own boxes cannot hold an object the query no longer shows. Here each hypothesis's own
proposals (the run's proposal method on the map image, cached beside the map features) are brought
into the query's frame by a homography estimated from the matched parts (mutual nearest neighbours in
feature space between the query's and the hypothesis's non-full parts; their box corners, OpenCV
RANSAC), or the identity when none can be estimated. The query is cropped at each warped box and that
crop is ranked like a query part, against the one reference part it came from: ``1 + #(entries of the
query's database strictly closer to the crop than that part)``. A part whose object is gone from the
query finds background at the expected place and ranks badly.
"""

from __future__ import annotations

import logging
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import cv2
import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.data.content import benchmark_fingerprint
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.markers import Count, Min, Positive, Weight
from lcdicd_zoo.proposals.base import proposal_boxes, reads_ground_truth
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.nbnn import part_distances
from lcdicd_zoo.store import obtain
from lcdicd_zoo.store.keys import cache_root, config_key, fingerprint

BOXES = "boxes.pt"
Alignment = Literal["parts", "identity"]
ALIGNMENTS = typing.get_args(Alignment)

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ReferenceParts:
    """How reference-side parts are made and aligned (the config ``conf/reference_parts/*.yaml``)."""

    alignment: Alignment = "parts"  # parts: a homography from the matched parts' box corners | identity
    top: Count | None = None  # hypotheses given reference parts, best first (None: all Y)
    min_matches: Count = 4  # mutual nearest-neighbour part pairs needed to estimate a homography
    ransac_px: Positive = 10.0  # RANSAC reprojection threshold on the box corners, query pixels
    # the homography maps the image to an area within [1/r, r] of it, convex
    max_area_ratio: Annotated[float, Min(1)] = 2.0
    min_side: Weight = 1.0  # a warped box clipped to the query narrower or lower than this (px) is dropped

    def __post_init__(self) -> None:
        if self.alignment not in ALIGNMENTS:
            raise ValueError(f"reference_parts.alignment must be one of {ALIGNMENTS}, got {self.alignment!r}")
        if self.top is not None and self.top < 1:
            raise ValueError(f"reference_parts.top must be >= 1 or null, got {self.top}")
        if self.min_matches < 1:
            raise ValueError(f"reference_parts.min_matches must be >= 1, got {self.min_matches}")


def mutual_matches(query_feats: Tensor, ref_feats: Tensor, ref_valid: Tensor) -> Tensor:
    """(n_q, D) query parts, (Y, n, D) hypotheses' parts with (Y, n) ``ref_valid`` -> (Y, n_q) long: the
    reference part matched to each query part, -1 where none. Part 0 (the full image) on either side is
    never matched; a pair is kept when each is the other's nearest (L2; ties: the lowest index)."""
    y, n = ref_valid.shape
    n_q = query_feats.shape[0]
    if n_q < 2 or n < 2:
        return torch.full((y, n_q), -1, dtype=torch.long, device=query_feats.device)
    d = torch.cdist(
        query_feats[None].expand(y, -1, -1), ref_feats, compute_mode="donot_use_mm_for_euclid_dist"
    )
    usable = ref_valid.clone()
    usable[:, 0] = False
    d = d.masked_fill(~usable[:, None, :], float("inf"))
    d[:, 0, :] = float("inf")
    best_ref = d.argmin(dim=2)  # (Y, n_q); argmin returns the first of equal minima
    best_query = d.argmin(dim=1)  # (Y, n)
    j = torch.arange(n_q, device=d.device)
    mutual = best_query.gather(1, best_ref) == j[None, :]
    finite = torch.isfinite(d.gather(2, best_ref[..., None])[..., 0])
    keep = mutual & finite
    keep[:, 0] = False
    return torch.where(keep, best_ref, torch.full_like(best_ref, -1))


def corners(boxes: Tensor) -> Tensor:
    """(n, 4) XYXY boxes -> (n, 4, 2) corners: top-left, top-right, bottom-right, bottom-left."""
    x0, y0, x1, y1 = boxes.unbind(dim=1)
    return torch.stack([torch.stack(c, dim=1) for c in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))], dim=1)


def plausible(homography: np.ndarray, width: int, height: int, max_area_ratio: float) -> bool:
    """The image's corners map to a finite convex quadrilateral of area within [1/r, r] of the image's."""
    if not np.all(np.isfinite(homography)):
        return False
    pts = cv2.perspectiveTransform(
        np.array([[[0, 0], [width, 0], [width, height], [0, height]]], dtype=np.float64), homography
    )[0]
    if not np.all(np.isfinite(pts)) or not cv2.isContourConvex(pts.astype(np.float32)):
        return False
    ratio = abs(cv2.contourArea(pts.astype(np.float32))) / float(width * height)
    return 1.0 / max_area_ratio <= ratio <= max_area_ratio


def part_homography(
    query_boxes: Tensor,
    ref_boxes: Tensor,
    match: Tensor,
    width: int,
    height: int,
    config: ReferenceParts,
) -> tuple[np.ndarray | None, str]:
    """The (3, 3) reference -> query homography from the corners of the matched box pairs (``match``
    (n_q,) of :func:`mutual_matches`, one hypothesis) and ``"parts"``, or None and why: ``few_matches``
    (under ``min_matches`` pairs), ``ransac`` (OpenCV found none) or ``implausible``."""
    j = torch.nonzero(match >= 0).flatten()
    if j.numel() < config.min_matches:
        return None, "few_matches"
    dst = corners(query_boxes[j].double()).reshape(-1, 2).cpu().numpy()
    src = corners(ref_boxes[match[j]].double()).reshape(-1, 2).cpu().numpy()
    homography, _ = cv2.findHomography(src, dst, cv2.RANSAC, float(config.ransac_px))
    if homography is None:
        return None, "ransac"
    if not plausible(homography, width, height, config.max_area_ratio):
        return None, "implausible"
    return homography, "parts"


def warp_boxes(
    boxes: Tensor, homography: np.ndarray | None, width: int, height: int, min_side: float
) -> tuple[Tensor, Tensor]:
    """(n, 4) reference boxes -> their (n, 4) query-frame boxes (the bounding box of the warped corners,
    clipped to the image; ``homography`` None = identity) and the (n,) bool of those kept (both sides
    ``>= min_side`` after clipping)."""
    if homography is None:
        warped = boxes.clone()
    else:
        h = torch.as_tensor(homography, dtype=torch.float64, device=boxes.device)
        pts = corners(boxes.double())  # (n, 4, 2)
        xyw = pts @ h[:, :2].T + h[:, 2]  # (n, 4, 3) homogeneous
        xy = xyw[..., :2] / xyw[..., 2:]
        warped = torch.cat([xy.amin(dim=1), xy.amax(dim=1)], dim=1).to(boxes.dtype)
    limit = torch.tensor([width, height, width, height], dtype=warped.dtype, device=warped.device)
    warped = torch.minimum(warped.clamp(min=0), limit)
    keep = ((warped[:, 2] - warped[:, 0]) >= min_side) & ((warped[:, 3] - warped[:, 1]) >= min_side)
    return warped, keep


def reference_part_ranks(
    crop_feats: Tensor, database: FeatureDatabase, rows: Tensor, slots: Tensor
) -> Tensor:
    """(P, D) query crops at warped reference boxes, each paired with database entry (``rows``, ``slots``)
    -> (P,) long ranks ``1 + #(real entries strictly closer to the crop than that entry)``: the query
    parts' rank (§6.4) with the one reference part as the target, on exact (cdist) L2 distances."""
    d = part_distances(crop_feats, database.feats, database.valid)  # (P, M, n), padded slots +inf
    target = d[torch.arange(d.shape[0], device=d.device), rows, slots]
    return (d.reshape(d.shape[0], -1) < target[:, None]).sum(dim=1) + 1


def map_boxes(
    bench: Benchmark,
    proposal: Any,
    *,
    cache_dir: str | None = None,
    use_cache: bool = True,
    device: str = "cpu",
    on_mismatch: str = "rebuild",
) -> dict[int, Tensor]:
    """Every map image's proposal boxes, as the map index computed them (one ``proposal_boxes`` call per
    image on the decoded image), cached as ``<cache>/features/map-boxes-<key>/boxes.pt`` keyed by the
    benchmark's content and the proposal's config."""
    ids = sorted(r.id for r in bench.by_role("map"))
    oracle = reads_ground_truth(proposal)

    def compute() -> dict[int, Tensor]:
        out = {}
        for i in ids:  # one proposal call per image, as encode_images makes them
            image = to_tensor(bench.load_image(i)).to(device)
            out[i] = (
                proposal_boxes(proposal, image, bench.annotations_of(i) if oracle else None).cpu().float()
            )
        return out

    if not use_cache:
        return compute()
    payload = {"benchmark": benchmark_fingerprint(bench, cache_dir), "proposal": fingerprint(proposal)}
    entry = cache_root(cache_dir) / "features" / f"map-boxes-{config_key(payload)}"
    built: list[dict[int, Tensor]] = []

    def build(tmp: Path) -> dict:
        boxes = compute()
        counts = torch.tensor([boxes[i].shape[0] for i in ids])
        torch.save(
            {"ids": torch.tensor(ids), "counts": counts, "boxes": torch.cat([boxes[i] for i in ids])},
            tmp / BOXES,
        )
        built.append(boxes)
        return {"kind": "map_boxes", "n_images": len(ids), "n_boxes": int(counts.sum())}

    obtain(entry, build, expected={"key": payload}, on_mismatch=on_mismatch, what="map boxes")
    if built:
        return built[0]
    try:
        data = torch.load(entry / BOXES, weights_only=True)
        parts = data["boxes"].split(data["counts"].tolist())
        out = {int(i): b for i, b in zip(data["ids"].tolist(), parts, strict=True)}
    except Exception as exc:  # noqa: BLE001 - verified bytes that do not load: report the file
        raise UserError(f"{entry / BOXES}: not a readable map-boxes file ({type(exc).__name__})") from exc
    if sorted(out) != ids:
        raise UserError(f"{entry / BOXES}: holds other map images than this benchmark's")
    return out
