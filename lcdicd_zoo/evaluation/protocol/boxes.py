"""Which pixels a box holds, and how much of it the selected cells cover (coverage, IoU).

Pixel membership is the rule of :mod:`lcdicd_zoo.data.boxes` (used everywhere, pixel metrics included):
a pixel belongs to a box when its centre lies in the half-open box, and a box holding no pixel centre
gets the one pixel containing its centre, so ``area(B) >= 1`` always. ``area(B)`` is the number of
pixels of B, not ``w * h``.
"""

from __future__ import annotations

import cv2
import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.data.boxes import box_pixel_ranges
from lcdicd_zoo.evaluation.protocol.cells import _check_cell_px, cell_extents, grid_shape

__all__ = ["box_areas", "box_coverage", "box_iou", "box_pixel_ranges", "selected_pixels_in_boxes"]

CONNECTIVITY = 4  # default for the iou mode: cells sharing an edge form one component


def box_areas(ranges: Tensor) -> Tensor:
    """Number of pixels of each box (int64) from :func:`box_pixel_ranges`."""
    return (ranges[:, 2] - ranges[:, 0]) * (ranges[:, 3] - ranges[:, 1])


def _check_grid(selected: Tensor, cell_px: int, height: int, width: int) -> tuple[int, int]:
    hw = grid_shape(height, width, cell_px)
    if selected.dim() < 2 or tuple(selected.shape[-2:]) != hw:
        raise ValueError(
            f"selection grid of shape {tuple(selected.shape)} does not match a {height}x{width} image with "
            f"cell_px={cell_px} (expected (..., {hw[0]}, {hw[1]}))"
        )
    return hw


def selected_pixels_in_boxes(
    selected: Tensor,
    ranges: Tensor,
    cell_px: int,
    height: int,
    width: int,
    *,
    owner: Tensor | None = None,
) -> Tensor:
    """Number of selected pixels inside each box: (..., n) int64 for a (..., h, w) bool cell selection.

    With ``owner`` (int64 (n,)), ``selected`` is (G, ..., h, w) for G images of the same size and
    box i is read against image ``owner[i]``: one batched call instead of a loop over images.

    This is the integral image P of the per-pixel selected mask (cells expanded to pixels, cropped to
    the image) read at each box's 4 corners: ``P(v1,u1) - P(v0,u1) - P(v1,u0) + P(v0,u0)``. P is not
    materialised: because selection is constant over a cell, P at any pixel corner is the bilinear
    interpolation of the cell-level integral of selected pixel counts, evaluated here in exact integer
    arithmetic. Cost is O(h * w + n) per selection, independent of the image's pixel count.
    """
    cell_px = _check_cell_px(cell_px)
    h, w = _check_grid(selected, cell_px, height, width)
    n = ranges.shape[0]
    if owner is None:
        lead = selected.shape[:-2]
        sel = selected.reshape(1, -1, h, w)
        owner = torch.zeros(n, dtype=torch.int64)
    else:
        lead = selected.shape[1:-2]
        sel = selected.reshape(selected.shape[0], -1, h, w)
    # int32 is exact: no count exceeds H * W < 2^31 (half the memory traffic of int64).
    dt = torch.int32 if height * width < 2**31 else torch.int64
    rows, cols = cell_extents(height, cell_px).to(dt), cell_extents(width, cell_px).to(dt)
    area = rows[:, None] * cols[None, :]
    sat = torch.zeros((*sel.shape[:2], h + 1, w + 1), dtype=dt)
    # sat[g, x, r, q] = selected pixels in cells [0, r) x [0, q) of selection x of image g
    sat[..., 1:, 1:] = (sel * area).cumsum(-2, dtype=dt).cumsum(-1, dtype=dt)

    def integral(v: Tensor, u: Tensor) -> Tensor:
        # Pixel corner (v, u) lies in cell (r, q) at offset (dv, du), 0 <= dv <= rows[r] (the image's
        # bottom edge maps onto the last cell row with dv = its full extent, so r + 1 <= h).
        r = torch.clamp(v // cell_px, max=h - 1)
        q = torch.clamp(u // cell_px, max=w - 1)
        dv, du = (v - r * cell_px)[:, None], (u - q * cell_px)[:, None]
        s00, s10, s01 = sat[owner, :, r, q], sat[owner, :, r + 1, q], sat[owner, :, r, q + 1]  # (n, X)
        # (s10 - s00) = rows[r] * (selected pixel columns left of q in cell row r): exact division.
        return (
            s00
            + dv * ((s10 - s00) // rows[r][:, None])
            + du * ((s01 - s00) // cols[q][:, None])
            + dv * du * sel[owner, :, r, q].to(dt)
        )

    u0, v0, u1, v1 = ranges.unbind(1)
    count = integral(v1, u1) - integral(v0, u1) - integral(v1, u0) + integral(v0, u0)
    return count.T.reshape(*lead, n).to(torch.int64)


def box_coverage(selected: Tensor, boxes: Tensor, cell_px: int, height: int, width: int) -> Tensor:
    """``area(B ∩ selected) / area(B)`` per box: (..., n) float64 for a (..., h, w) bool cell selection.

    A per-pixel mask is the case ``cell_px=1``. Pixel membership: see the module docstring.
    """
    ranges = box_pixel_ranges(boxes, height, width)
    count = selected_pixels_in_boxes(selected, ranges, cell_px, height, width)
    return count.to(torch.float64) / box_areas(ranges).to(torch.float64)


def box_iou(
    selected: Tensor,
    boxes: Tensor,
    cell_px: int,
    height: int,
    width: int,
    *,
    connectivity: int = CONNECTIVITY,
) -> Tensor:
    """``IoU(B, U)`` per box, U = union of the connected components of selected cells that touch B.

    Components are found on the cell grid (``connectivity`` 4: cells sharing an edge; 8: also a
    corner) and measured in pixels (cropped to the image). A component touches B when it holds at
    least one pixel of B. Since every selected pixel of B lies in such a component,
    ``|B ∩ U| = |B ∩ selected|`` and ``IoU = inter / (|B| + |U| - inter)``; it is 0 when nothing is
    selected in B. Returns (..., n) float64 for a (..., h, w) bool selection.
    """
    if connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")
    cell_px = _check_cell_px(cell_px)
    h, w = _check_grid(selected, cell_px, height, width)
    lead = selected.shape[:-2]
    sel = selected.reshape(-1, h, w)
    ranges = box_pixel_ranges(boxes, height, width)
    n = ranges.shape[0]
    inter = selected_pixels_in_boxes(sel, ranges, cell_px, height, width).to(torch.float64)
    box_px = box_areas(ranges).to(torch.float64)
    if n == 0:
        return inter.reshape(*lead, 0)
    area = (cell_extents(height, cell_px)[:, None] * cell_extents(width, cell_px)[None, :]).flatten()
    # Cells holding at least one pixel of each box: rows r0..r1, columns q0..q1 (inclusive).
    u0, v0, u1, v1 = ranges.unbind(1)
    r0, r1, q0, q1 = v0 // cell_px, (v1 - 1) // cell_px, u0 // cell_px, (u1 - 1) // cell_px
    rr = torch.arange(h)[None, :, None]
    qq = torch.arange(w)[None, None, :]
    in_box = (
        (rr >= r0[:, None, None])
        & (rr <= r1[:, None, None])
        & (qq >= q0[:, None, None])
        & (qq <= q1[:, None, None])
    ).reshape(n, h * w)
    out = torch.empty_like(inter)
    for i in range(sel.shape[0]):  # one cv2 labelling per top-X selection (C code over the cell grid)
        n_labels, labels_np = cv2.connectedComponents(
            sel[i].numpy().astype(np.uint8), connectivity=connectivity
        )
        labels = torch.from_numpy(labels_np).long().flatten()
        comp_px = torch.bincount(labels, weights=area.to(torch.float64), minlength=n_labels)
        touched = torch.zeros((n, n_labels), dtype=torch.float64)
        touched.scatter_reduce_(1, labels.expand(n, -1), in_box.to(torch.float64), reduce="amax")
        touched[:, 0] = 0.0  # label 0 is the unselected background
        union_px = touched @ comp_px
        out[i] = inter[i] / (box_px + union_px - inter[i])
    return out.reshape(*lead, n)
