"""The cell grid of the top-X protocol: ``cell_px x cell_px`` cells, a cell's LoC = max of its pixels.

Cell (r, q) holds the pixels with row in ``[r*cell_px, min((r+1)*cell_px, H))`` and column in
``[q*cell_px, min((q+1)*cell_px, W))``: the grid starts at the top-left corner and the last row /
column of cells is partial when H or W is not a multiple of ``cell_px`` (max over the pixels that exist).
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor


def _check_cell_px(cell_px: int) -> int:
    if isinstance(cell_px, bool) or int(cell_px) != cell_px or cell_px < 1:
        raise ValueError(f"cell_px must be a positive integer, got {cell_px!r}")
    return int(cell_px)


def grid_shape(height: int, width: int, cell_px: int) -> tuple[int, int]:
    """(h, w) = (ceil(H / cell_px), ceil(W / cell_px)): the number of cell rows and columns."""
    cell_px = _check_cell_px(cell_px)
    return math.ceil(height / cell_px), math.ceil(width / cell_px)


def cell_extents(length: int, cell_px: int) -> Tensor:
    """Pixel extent of each cell along one axis (int64): ``cell_px`` except a partial last cell."""
    n = math.ceil(length / cell_px)
    ext = torch.full((n,), cell_px, dtype=torch.int64)
    ext[-1] = length - (n - 1) * cell_px
    return ext


def cell_scores(loc: Tensor, cell_px: int = 10) -> Tensor:
    """Max-pool a finite (H, W) LoC map to its (ceil(H/cell_px), ceil(W/cell_px)) cell grid.

    ``ceil_mode=True`` without padding makes the last window start inside the image and take the max
    over the pixels that exist, which is exactly the partial-edge-cell rule. The input must be finite
    (see :func:`lcdicd_zoo.evaluation.inputs.as_loc_map`); the dtype is kept.
    """
    cell_px = _check_cell_px(cell_px)
    if loc.dim() != 2 or loc.numel() == 0:
        raise ValueError(f"LoC map must be a non-empty 2-D (H, W) tensor, got shape {tuple(loc.shape)}")
    if not loc.is_floating_point():
        loc = loc.to(torch.float64)
    if cell_px == 1:
        return loc
    return F.max_pool2d(loc[None, None], kernel_size=cell_px, stride=cell_px, ceil_mode=True)[0, 0]


def cells_to_pixels(cells: Tensor, cell_px: int, height: int, width: int) -> Tensor:
    """Expand a (..., h, w) cell grid to (..., H, W) pixels (each cell repeated, cropped to the image)."""
    cell_px = _check_cell_px(cell_px)
    if tuple(cells.shape[-2:]) != grid_shape(height, width, cell_px):
        raise ValueError(
            f"cell grid of shape {tuple(cells.shape[-2:])} does not match a {height}x{width} image "
            f"with cell_px={cell_px} (expected {grid_shape(height, width, cell_px)})"
        )
    px = cells.repeat_interleave(cell_px, dim=-2).repeat_interleave(cell_px, dim=-1)
    return px[..., :height, :width]
