"""Drawing the façades: wall and masonry, the window grid, cornice, plinth, shop sign and doors."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lcdicd_zoo.data.synthetic.assets import PlaceAssets
from lcdicd_zoo.data.synthetic.layout import Building, PlaceLayout
from lcdicd_zoo.data.synthetic.painter import Painter
from lcdicd_zoo.data.synthetic.seasons import SeasonCtx
from lcdicd_zoo.data.synthetic.styles import BuildingStyle
from lcdicd_zoo.data.synthetic.world import World

_PX = 1.0  # one pixel, the thinnest visible line


def draw_building(
    p: Painter, world: World, layout: PlaceLayout, b: Building, assets: PlaceAssets, ctx: SeasonCtx
) -> None:
    """One façade from its top down to the base line; in snowy seasons, snow on sills and roof edge.

    The façade is composed in a float array over its pixel box (``wall``) and written in one go.
    """
    st = world.building_styles[b.style]
    sty = ctx.style
    u = world.u
    ix0, ix1 = max(int(round(b.x0)), 0), min(int(round(b.x1)), p.w)
    iy0, iy1 = max(int(round(b.y_top)), 0), min(int(round(layout.y_base)) + 1, p.h)
    if ix1 <= ix0 or iy1 <= iy0:
        return
    yy = np.arange(iy0, iy1, dtype=np.float32)[:, None] + 0.5
    xx = np.arange(ix0, ix1, dtype=np.float32)[None, :] + 0.5
    tex = assets.wall[iy0:iy1, ix0:ix1]
    wall = _wall(st, layout, b, yy, tex, assets.stain[iy0:iy1, ix0:ix1])
    _masonry(wall, st, layout, b, xx, yy, u)
    trim = np.asarray(st.trim_rgb, np.float32)
    grid = _window_grid(st, layout, b, xx, yy, u)
    # Glass reflects the session's sky.
    hor = np.asarray(sty.sky_horizon_rgb, np.float32)
    glass_base = np.asarray(st.glass_rgb, np.float32) * 0.7 + hor * 0.3
    _glaze(wall, grid, st, layout, b, tex, glass_base, trim)
    if sty.branch_snow > 0.2:
        _sill_snow(wall, grid, u)
    _cornice_and_plinth(wall, layout, b, yy, u, trim)
    if b.sign:
        _shop_sign(wall, st, layout, b, xx, yy, u, grid.gf)
    _doors(wall, st, layout, b, xx, yy, tex, u, grid.frame_t, glass_base, trim)
    p.img[iy0:iy1, ix0:ix1] = wall
    p.lab[iy0:iy1, ix0:ix1] = 255
    if sty.branch_snow > 0.2:
        _roof_snow(p, b, assets, ix0, ix1, u, sty.branch_snow)


def _wall(
    st: BuildingStyle, layout: PlaceLayout, b: Building, yy: np.ndarray, tex: np.ndarray, stain: np.ndarray
) -> np.ndarray:
    """The bare wall colour: the style's colour, this building's tint, texture and stains."""
    wall = np.asarray(st.wall_rgb, np.float32) * (b.tint * (0.86 + 0.28 * tex))[..., None]
    wall = wall * (0.92 + 0.16 * stain)[..., None]
    # Slightly lighter at the top (sky light), darker near the ground (ambient occlusion).
    vert = 1.04 - 0.1 * ((yy - b.y_top) / max(layout.y_base - b.y_top, 1.0))
    return wall * vert[..., None]


def _masonry(
    wall: np.ndarray,
    st: BuildingStyle,
    layout: PlaceLayout,
    b: Building,
    xx: np.ndarray,
    yy: np.ndarray,
    u: float,
) -> None:
    """Brick courses with mortar, or the panel joints of concrete; glass and stucco walls stay plain."""
    if st.kind == "brick":
        bh = max(st.brick_h * u, 2.5)
        bw = bh * 2.6
        row = np.floor((layout.y_base - yy) / bh)
        off = (row % 2) * bw * 0.5
        col = np.floor((xx - b.x0 + off) / bw)
        jit = ((row * 73.0 + col * 37.0) % 17.0) / 17.0 - 0.5
        wall *= (1.0 + 0.12 * jit)[..., None]
        mortar = (((layout.y_base - yy) % bh) < max(0.18 * bh, 0.6)) | (
            ((xx - b.x0 + off) % bw) < max(0.12 * bw, 0.6)
        )
        wall[mortar] = wall[mortar] * 0.55 + 0.35
    elif st.kind == "concrete":
        pw = st.win_pitch * u * 2.0
        joint = (((xx - b.x0) % pw) < _PX) | (((layout.y_base - yy) % (st.floor_h * u)) < _PX)
        wall[joint] *= 0.8


@dataclass(frozen=True)
class _WindowGrid:
    """Where the windows and their frames lie on a façade (arrays broadcast to the façade's box)."""

    pitch: float  # column pitch, px
    gf: float  # ground-floor height, px (the grid starts above it)
    cidx: np.ndarray  # window column of each pixel column
    fidx: np.ndarray  # floor of each pixel row
    fx: np.ndarray  # position within the column's pitch
    fy: np.ndarray  # height above the floor's bottom
    ww: float  # window width
    wh: float  # window height
    sill: float  # height of the window's bottom above the floor's bottom
    frame_t: float  # frame thickness
    in_grid: np.ndarray
    frame_x: np.ndarray
    window: np.ndarray
    frame: np.ndarray


def _window_grid(
    st: BuildingStyle, layout: PlaceLayout, b: Building, xx: np.ndarray, yy: np.ndarray, u: float
) -> _WindowGrid:
    pitch = st.win_pitch * u
    floor_h = st.floor_h * u
    gf = st.ground_floor_h * u
    bw_px = b.x1 - b.x0
    ncols = max(int((bw_px - 0.04 * u) // pitch), 1)
    x_start = b.x0 + 0.5 * (bw_px - ncols * pitch)
    rel_x = xx - x_start
    cidx = np.floor(rel_x / pitch)
    fx = rel_x - cidx * pitch
    rel_y = (layout.y_base - gf) - yy
    fidx = np.floor(rel_y / floor_h)
    fy = rel_y - fidx * floor_h  # 0 at the floor's bottom
    ww, wh = st.win_w * pitch, st.win_h * floor_h
    sill = 0.5 * (floor_h - wh)
    in_grid = (cidx >= 0) & (cidx < ncols) & (fidx >= 0) & (yy > b.y_top + 0.35 * floor_h)
    win_x = np.abs(fx - pitch / 2) < ww / 2
    win_y = (fy >= sill) & (fy < sill + wh)
    frame_t = max(0.0035 * u, 0.7)
    frame_x = np.abs(fx - pitch / 2) < ww / 2 + frame_t
    frame_y = (fy >= sill - frame_t) & (fy < sill + wh + frame_t)
    window = in_grid & win_x & win_y
    frame = in_grid & frame_x & frame_y & ~window
    return _WindowGrid(pitch, gf, cidx, fidx, fx, fy, ww, wh, sill, frame_t, in_grid, frame_x, window, frame)


def _glaze(
    wall: np.ndarray,
    g: _WindowGrid,
    st: BuildingStyle,
    layout: PlaceLayout,
    b: Building,
    tex: np.ndarray,
    glass_base: np.ndarray,
    trim: np.ndarray,
) -> None:
    """Window panes and frames; each window has its own blinds / interior brightness."""
    wrel = np.clip((g.fy - g.sill) / max(g.wh, 1.0), 0, 1)
    cell = (g.cidx * 13.0 + g.fidx * 7.0 + b.style * 3.0 + layout.place) % 11.0 / 11.0
    wrel, cell = np.broadcast_to(wrel, g.window.shape), np.broadcast_to(cell, g.window.shape)
    wv, cv = wrel[g.window], cell[g.window]
    glass = glass_base * (0.75 + 0.5 * wv + 0.25 * (cv - 0.5))[:, None]
    blinds = (cv < st.blinds) & (wv > 0.45)
    glass[blinds] = np.array([0.78, 0.74, 0.64], np.float32) * (0.8 + 0.2 * wv[blinds])[:, None]
    if g.ww > 5:  # wide enough for a mullion to show
        glass[(np.abs(np.broadcast_to(g.fx, g.window.shape)[g.window] - g.pitch / 2) < 0.5)] = trim * 0.9
    wall[g.window] = glass
    wall[g.frame] = trim * (0.9 + 0.2 * tex[g.frame])[:, None]


def _sill_snow(wall: np.ndarray, g: _WindowGrid, u: float) -> None:
    """Snow on the sills (just below each window) and ledges."""
    sill_band = (
        g.in_grid
        & g.frame_x
        & (g.fy >= g.sill - g.frame_t - max(0.004 * u, 0.8))
        & (g.fy < g.sill - g.frame_t * 0.2)
    )
    wall[sill_band] = 0.93


def _cornice_and_plinth(
    wall: np.ndarray, layout: PlaceLayout, b: Building, yy: np.ndarray, u: float, trim: np.ndarray
) -> None:
    shape = wall.shape[:2]
    cor = yy < b.y_top + max(0.012 * u, 1.5)
    wall[np.broadcast_to(cor, shape)] = trim * 0.95
    plinth = yy > layout.y_base - max(0.012 * u, 1.0)
    wall[np.broadcast_to(plinth, shape)] *= 0.65


def _shop_sign(
    wall: np.ndarray,
    st: BuildingStyle,
    layout: PlaceLayout,
    b: Building,
    xx: np.ndarray,
    yy: np.ndarray,
    u: float,
    gf: float,
) -> None:
    """A shop / department sign above the ground floor: a plate with a row of letter blocks."""
    bw_px = b.x1 - b.x0
    sc = b.x0 + bw_px * (0.3 + 0.4 * ((layout.place * 7 + b.style) % 5) / 4.0)
    half = min(0.12 * u, 0.3 * bw_px)
    sy = layout.y_base - gf + 0.004 * u
    band = (np.abs(yy - sy) < 0.014 * u) & (np.abs(xx - sc) < half)
    letters = (((xx - sc + half) % (0.016 * u)) < 0.011 * u) & (np.abs(yy - sy) < 0.006 * u)
    letters = letters & (np.abs(xx - sc) < half - 0.012 * u)
    sign_col = np.asarray(st.door_rgb, np.float32) * 0.9
    # Light letters on a dark plate, dark ones on a light plate.
    ink = np.float32(0.92) if sign_col.mean() < 0.5 else np.float32(0.1)
    wall[band] = sign_col
    wall[band & letters] = ink


def _doors(
    wall: np.ndarray,
    st: BuildingStyle,
    layout: PlaceLayout,
    b: Building,
    xx: np.ndarray,
    yy: np.ndarray,
    tex: np.ndarray,
    u: float,
    frame_t: float,
    glass_base: np.ndarray,
    trim: np.ndarray,
) -> None:
    """Framed doors standing on the base line, each with a glass panel."""
    for d0, d1 in b.doors:
        door = (xx >= d0) & (xx < d1) & (yy > layout.y_base - 0.1 * u)
        dframe = (xx >= d0 - frame_t) & (xx < d1 + frame_t) & (yy > layout.y_base - 0.1 * u - frame_t) & ~door
        dglass = np.abs(xx - (d0 + d1) / 2) < (d1 - d0) * 0.3
        dglass = dglass & (yy > layout.y_base - 0.09 * u) & (yy < layout.y_base - 0.045 * u)
        wall[door] = np.asarray(st.door_rgb, np.float32) * (0.9 + 0.2 * tex[door])[:, None]
        wall[door & dglass] = glass_base * 0.9
        wall[dframe] = trim * 0.8


def _roof_snow(
    p: Painter, b: Building, assets: PlaceAssets, ix0: int, ix1: int, u: float, branch_snow: float
) -> None:
    """Snow on the roof edge, with a ragged top (drawn above the façade's box, over the sky)."""
    sh = max(0.01 * u * branch_snow, 1.0)
    sy0 = max(int(np.floor(b.y_top - sh)) - 1, 0)
    sy1 = max(int(np.ceil(b.y_top)) + 1, 0)
    if sy1 > sy0:
        ys = np.arange(sy0, sy1, dtype=np.float32)[:, None] + 0.5
        rag = (assets.grain[sy0:sy1, ix0:ix1] - 0.5) * sh
        m = (ys > b.y_top - sh + rag) & (ys < b.y_top + 1)
        reg = p.img[sy0:sy1, ix0:ix1]
        reg[m] = np.array([0.92, 0.93, 0.95], np.float32)
