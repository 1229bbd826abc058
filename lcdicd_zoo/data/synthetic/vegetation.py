"""Drawing trees (conifers, and deciduous trees from bare branches to a full crown) and hedges."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lcdicd_zoo.data.synthetic.assets import PlaceAssets
from lcdicd_zoo.data.synthetic.config import SeasonStyle
from lcdicd_zoo.data.synthetic.layout import Hedge, Tree
from lcdicd_zoo.data.synthetic.noise import NO_SESSION, Purpose, fbm, rng_for
from lcdicd_zoo.data.synthetic.painter import Painter
from lcdicd_zoo.data.synthetic.seasons import SeasonCtx
from lcdicd_zoo.data.synthetic.styles import TreeStyle
from lcdicd_zoo.data.synthetic.world import World

_HEDGE_KEY = 1000  # hedges' keys in ``PlaceAssets.crowns`` and texture streams (trees use their index)
_CROWN_STREAM = 100  # + tree index: the place-texture stream of a tree's crown noise
_FOLIAGE_STREAM = 200  # + tree index: the session-texture stream of a crown's colour mix


def _smooth(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


@dataclass(frozen=True)
class _Crown:
    """A crown's pixel box and the crown-relative coordinates of its pixel centres (±1 at the rim)."""

    x0: int
    x1: int
    y0: int
    y1: int
    rx: float
    xx: np.ndarray  # (1, x1 - x0)
    yy: np.ndarray  # (y1 - y0, 1)


def draw_tree(
    p: Painter, world: World, tree: Tree, idx: int, assets: PlaceAssets, ctx: SeasonCtx, place: int
) -> None:
    """A tree: trunk, then a conifer's tiers or a deciduous tree's branches and seasonal foliage."""
    st = world.tree_styles[tree.style]
    trunk_h = 0.38 * tree.height
    bark = np.asarray(st.trunk_rgb, np.float32)
    _trunk(p, tree, st, trunk_h, bark, assets)
    crown = _crown_box(p, tree, st, trunk_h)
    if crown is None:
        return
    n = _crown_noise(world, assets, place, idx, crown)
    if st.kind == "conifer":
        _conifer_crown(p, crown, n, st, ctx.style, assets)
        return
    _draw_branches(p, tree, bark, ctx.style)
    if ctx.style.foliage_density < 0.02:
        return
    _foliage(p, crown, n, st, ctx, assets, idx)


def _trunk(
    p: Painter, tree: Tree, st: TreeStyle, trunk_h: float, bark: np.ndarray, assets: PlaceAssets
) -> None:
    h = tree.height
    tw = max(0.05 * h, 1.5)
    p.poly(
        np.array(
            [
                [tree.x - tw / 2, tree.y],
                [tree.x + tw / 2, tree.y],
                [tree.x + tw * 0.3, tree.y - trunk_h - (0.1 * h if st.kind == "conifer" else 0)],
                [tree.x - tw * 0.3, tree.y - trunk_h - (0.1 * h if st.kind == "conifer" else 0)],
            ]
        ),
        bark,
        tex=assets.stain,
        tex_amp=0.25,
    )


def _crown_box(p: Painter, tree: Tree, st: TreeStyle, trunk_h: float) -> _Crown | None:
    """The crown's box (its ellipse plus a margin for the ragged rim), or None when off the canvas."""
    h = tree.height
    rx, ry = st.crown_w * h, st.crown_h * h
    cx, cy = tree.x, tree.y - trunk_h - ry * 0.85
    x0, x1 = max(int(cx - rx * 1.3), 0), min(int(cx + rx * 1.3) + 1, p.w)
    y0, y1 = max(int(cy - ry * 1.3), 0), min(int(cy + ry * 1.3) + 1, p.h)
    if x1 <= x0 or y1 <= y0:
        return None
    yy = (np.arange(y0, y1, dtype=np.float32)[:, None] + 0.5 - cy) / ry
    xx = (np.arange(x0, x1, dtype=np.float32)[None, :] + 0.5 - cx) / rx
    return _Crown(x0, x1, y0, y1, rx, xx, yy)


def _crown_noise(world: World, assets: PlaceAssets, place: int, idx: int, c: _Crown) -> np.ndarray:
    """The crown's shape noise; its stream is session-independent, so seasons change only how full it is."""
    if idx not in assets.crowns:
        rng = rng_for(world.cfg.seed, place, NO_SESSION, Purpose.PLACE_TEXTURE, _CROWN_STREAM + idx)
        assets.crowns[idx] = fbm(rng, c.y1 - c.y0, c.x1 - c.x0, max(c.rx / 2.5, 2.0), octaves=4)
    return assets.crowns[idx]


def _conifer_crown(
    p: Painter, c: _Crown, n: np.ndarray, st: TreeStyle, sty: SeasonStyle, assets: PlaceAssets
) -> None:
    """Tiers of needles, evergreen; snow rests on the upper side of each tier in winter."""
    xx, yy = c.xx, c.yy
    grain = assets.grain[c.y0 : c.y1, c.x0 : c.x1]
    tiers = 4
    rel = (yy + 1.0) / 2.0  # 0 at the top, 1 at the bottom of the crown
    tier_pos = (rel * tiers) % 1.0
    width = (0.25 + 0.75 * rel) * (0.55 + 0.45 * tier_pos)
    m = (np.abs(xx) < width + 0.25 * (n - 0.5)) & (rel > 0) & (rel < 1.05)
    green = np.array([0.12, 0.25, 0.14], np.float32) * np.asarray(st.tint, np.float32)
    col = green * (0.65 + 0.6 * n + 0.25 * (grain - 0.5))[..., None] * (1.1 - 0.35 * tier_pos)[..., None]
    if sty.branch_snow > 0:
        snow = (tier_pos < 0.35) & (grain + 0.6 * n > 1.25 - 0.55 * sty.branch_snow)
        col = np.where(snow[..., None], np.float32(0.9) * (0.9 + 0.1 * grain)[..., None], col)
    p.img[c.y0 : c.y1, c.x0 : c.x1][m] = col[m]
    p.lab[c.y0 : c.y1, c.x0 : c.x1][m] = 255


def _draw_branches(p: Painter, tree: Tree, bark: np.ndarray, sty: SeasonStyle) -> None:
    """The layout's branch segments (they show through a sparse crown), with snow on the thick ones."""
    for x_a, y_a, x_b, y_b, t in tree.branches:
        p.line(np.array([[x_a, y_a], [x_b, y_b]]), max(t, 1.0), bark * 0.85)
        if sty.branch_snow > 0.1 and t >= 1.5:
            p.line(
                np.array([[x_a, y_a - 0.45 * t], [x_b, y_b - 0.45 * t]]),
                max(t * 0.45, 1.0),
                (0.9, 0.91, 0.93),
            )


def _foliage(
    p: Painter, c: _Crown, n: np.ndarray, st: TreeStyle, ctx: SeasonCtx, assets: PlaceAssets, idx: int
) -> None:
    """A deciduous crown filled to the season's foliage density, in the season's two leaf colours."""
    sty = ctx.style
    xx, yy = c.xx, c.yy
    grain = assets.grain[c.y0 : c.y1, c.x0 : c.x1]
    srng = rng_for(*ctx.rng_seed, Purpose.SESSION_TEXTURE, _FOLIAGE_STREAM + idx)
    d = sty.foliage_density
    r2 = xx**2 + yy**2
    f = (1.0 - r2) + 1.1 * (n - 0.5)
    t = 0.95 - 1.05 * d
    m = f > t
    mix = _smooth((fbm(srng, c.y1 - c.y0, c.x1 - c.x0, max(c.rx / 2.0, 2.0), octaves=2) - 0.35) * 3.0)
    a = np.asarray(sty.foliage_rgb, np.float32) * np.asarray(st.tint, np.float32)
    b = np.asarray(sty.foliage_alt_rgb, np.float32) * np.asarray(st.tint, np.float32)
    col = a + (b - a) * mix[..., None]
    # Sun from the upper side, self-shadow where the crown thins out, and leaf grain.
    light = 0.78 + 0.32 * (-yy * 0.6 - xx * ctx.sun * 0.4).clip(-1, 1)
    depth = 0.7 + 0.3 * np.clip((f - t) / 0.35, 0, 1)
    col = col * (light * depth * (0.8 + 0.4 * grain))[..., None]
    if st.flowering and ctx.name == "SP":
        bloom = grain > 0.72
        col = np.where(bloom[..., None], np.array([0.95, 0.85, 0.9], np.float32), col)
    p.img[c.y0 : c.y1, c.x0 : c.x1][m] = col[m]
    p.lab[c.y0 : c.y1, c.x0 : c.x1][m] = 255


def draw_hedge(
    p: Painter, world: World, hedge: Hedge, idx: int, assets: PlaceAssets, ctx: SeasonCtx, place: int
) -> None:
    """A clipped hedge with an uneven top, evergreen or following the season's foliage."""
    st = ctx.style
    x0, x1 = max(int(np.floor(hedge.x0)), 0), min(int(np.ceil(hedge.x1)), p.w)
    y1 = min(int(np.ceil(hedge.y)), p.h)
    y0 = max(int(np.floor(hedge.y - 1.4 * hedge.height)), 0)
    if x1 <= x0 or y1 <= y0:
        return
    key = _HEDGE_KEY + idx
    if key not in assets.crowns:
        rng = rng_for(world.cfg.seed, place, NO_SESSION, Purpose.PLACE_TEXTURE, key)
        assets.crowns[key] = fbm(rng, 1, p.w, 0.03 * world.u, octaves=3)[0]
    top = hedge.y - hedge.height * (0.75 + 0.5 * assets.crowns[key][x0:x1])
    yy = np.arange(y0, y1, dtype=np.float32)[:, None] + 0.5
    m = yy >= top[None, :]
    grain = assets.grain[y0:y1, x0:x1]
    n = assets.wall[y0:y1, x0:x1]
    n3 = n[..., None]
    if hedge.evergreen:
        col = np.array([0.13, 0.27, 0.12], np.float32) * np.ones_like(n3)
        density = 1.0
    else:
        bare = np.array([0.36, 0.3, 0.24], np.float32)
        a, c = np.asarray(st.foliage_rgb, np.float32), np.asarray(st.foliage_alt_rgb, np.float32)
        density = st.foliage_density
        leaf = a + (c - a) * np.clip((n3 - 0.3) * 2.5, 0.0, 1.0)
        col = bare + (leaf - bare) * min(1.0, density * 1.3)
    # Hedges sit in their own shade; leaves give a strong fine texture, the top catches the light.
    lit = 0.8 + 0.3 * (yy - top[None, :] < max(0.15 * hedge.height, 1.0))
    col = col * (0.72 * (0.55 + 0.9 * grain) * lit)[..., None]
    if not hedge.evergreen and density < 0.5:
        # A leafless hedge: a tangle of twigs with the wall / lawn showing through.
        m = m & (grain > 0.35 + 0.3 * (1.0 - density))
    if st.branch_snow > 0.2:
        snow_top = (yy - top[None, :]) < max(0.25 * hedge.height * st.branch_snow, 1.0)
        col = np.where(snow_top[..., None], np.float32(0.92) * (0.92 + 0.08 * grain)[..., None], col)
    region = p.img[y0:y1, x0:x1]
    region[m] = col[m]
    p.lab[y0:y1, x0:x1][m] = 255
