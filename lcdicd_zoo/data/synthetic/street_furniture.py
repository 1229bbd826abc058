"""Drawing street furniture (lamps, signs, benches, bins, bollards, hydrants, bike racks) and fences."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lcdicd_zoo.data.synthetic.layout import Fence, Prop
from lcdicd_zoo.data.synthetic.painter import Painter
from lcdicd_zoo.data.synthetic.seasons import SeasonCtx
from lcdicd_zoo.data.synthetic.world import World

_SNOW_RGB = (0.92, 0.93, 0.95)


def draw_prop(p: Painter, world: World, prop: Prop, ctx: SeasonCtx) -> None:
    """One prop at its base point, sized by its depth scale; benches and bins carry snow in winter."""
    snow = ctx.style.branch_snow > 0.2
    _PROP_DRAWERS[prop.kind](p, prop, world.u, np.asarray(prop.color, np.float32), snow)


# Each drawer gets the prop (base point, depth scale, variant), u, the prop's colour and whether it snows.


def _lamp(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    hgt = 0.5 * u * s
    w = max(0.012 * u * s, 1.0)
    p.rect(x - w / 2, y - hgt, x + w / 2, y, c, vgrad=(1.1, 0.8))
    arm = 0.06 * u * s * (1 if prop.variant % 2 else -1)
    p.line(np.array([[x, y - hgt], [x + arm, y - hgt - 0.01 * u * s]]), max(w * 0.6, 1.0), c)
    p.ellipse(x + arm, y - hgt - 0.005 * u * s, max(0.018 * u * s, 1.0), max(0.008 * u * s, 1.0), c * 0.8)


def _sign(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    hgt = 0.3 * u * s
    w = max(0.008 * u * s, 1.0)
    p.rect(x - w / 2, y - hgt, x + w / 2, y, (0.55, 0.56, 0.58))
    r = max(0.028 * u * s, 1.5)
    plate = [(0.75, 0.12, 0.1), (0.1, 0.3, 0.65), (0.9, 0.9, 0.88), (0.1, 0.45, 0.25)][prop.variant]
    if prop.variant in (0, 1):
        p.ellipse(x, y - hgt, r, r, plate)
    else:
        p.rect(x - r, y - hgt - r * 0.8, x + r, y - hgt + r * 0.8, plate)


def _bench(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    bw, bh = 0.16 * u * s, 0.07 * u * s
    wood = np.array([0.45, 0.3, 0.18], np.float32) if prop.variant % 2 else c
    for lx in (x - bw * 0.4, x + bw * 0.4):
        p.rect(lx - bw * 0.03, y - bh * 0.55, lx + bw * 0.03, y, c * 0.7)
    p.rect(x - bw / 2, y - bh * 0.62, x + bw / 2, y - bh * 0.5, wood)
    p.rect(x - bw / 2, y - bh, x + bw / 2, y - bh * 0.72, wood * 0.9)
    if snow:
        p.rect(x - bw / 2, y - bh * 0.7, x + bw / 2, y - bh * 0.6, _SNOW_RGB)


def _bin(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    bw, bh = 0.05 * u * s, 0.09 * u * s
    p.rect(x - bw / 2, y - bh, x + bw / 2, y, c, vgrad=(1.1, 0.75))
    p.rect(x - bw * 0.58, y - bh * 1.08, x + bw * 0.58, y - bh * 0.94, c * 0.8)
    if snow:
        p.rect(x - bw * 0.58, y - bh * 1.16, x + bw * 0.58, y - bh * 1.06, _SNOW_RGB)


def _bollards(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    for k in range(3 + prop.variant % 3):
        bx = x + (k - 1.5) * 0.05 * u * s
        w, hgt = max(0.012 * u * s, 1.0), 0.06 * u * s
        p.rect(bx - w / 2, y - hgt, bx + w / 2, y, c * 1.2, vgrad=(1.2, 0.8))


def _hydrant(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    w, hgt = 0.022 * u * s, 0.05 * u * s
    col = (0.75, 0.15, 0.1) if prop.variant % 2 else (0.85, 0.7, 0.15)
    p.rect(x - w / 2, y - hgt, x + w / 2, y, col, vgrad=(1.15, 0.8))
    p.ellipse(x, y - hgt, w * 0.55, w * 0.4, col)


def _rack(p: Painter, prop: Prop, u: float, c: np.ndarray, snow: bool) -> None:
    x, y, s = prop.x, prop.y, prop.scale
    for k in range(3):
        bx = x + (k - 1) * 0.045 * u * s
        r = 0.025 * u * s
        pts = np.array(
            [[bx - r, y], [bx - r, y - r * 1.4], [bx, y - r * 2.0], [bx + r, y - r * 1.4], [bx + r, y]]
        )
        p.line(pts, max(0.004 * u * s, 1.0), (0.6, 0.6, 0.62))


_PROP_DRAWERS: dict[str, Callable[[Painter, Prop, float, np.ndarray, bool], None]] = {
    "lamp": _lamp,
    "sign": _sign,
    "bench": _bench,
    "bin": _bin,
    "bollards": _bollards,
    "hydrant": _hydrant,
    "rack": _rack,
}


def draw_fence(p: Painter, world: World, fence: Fence) -> None:
    """Two rails and evenly spaced posts along the fence's run."""
    u = world.u
    c = np.asarray(fence.color, np.float32)
    t = max(fence.height * 0.06, 1.0)
    for ry in (0.3, 0.85):
        yy = fence.y - fence.height * ry
        p.rect(fence.x0, yy - t / 2, fence.x1, yy + t / 2, c)
    step = 0.045 * u
    n = int((fence.x1 - fence.x0) / max(step, 1.0)) + 1
    for k in range(n):
        fx = fence.x0 + k * step
        p.rect(fx - t / 2, fence.y - fence.height, fx + t / 2, fence.y, c)
