"""Drawing the ground bands (lawn, sidewalk, curb, road, verge) and the season's snow and leaves."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lcdicd_zoo.data.synthetic.assets import PlaceAssets
from lcdicd_zoo.data.synthetic.config import SeasonStyle
from lcdicd_zoo.data.synthetic.layout import PlaceLayout, depth_scale
from lcdicd_zoo.data.synthetic.noise import coverage_mask, smooth_fbm, standardise
from lcdicd_zoo.data.synthetic.painter import Painter
from lcdicd_zoo.data.synthetic.seasons import SeasonCtx
from lcdicd_zoo.data.synthetic.world import World


@dataclass(frozen=True)
class _Bands:
    """The ground's bands as row slices relative to its first row ``y0`` (empty where a band is absent)."""

    y0: int
    lawn: slice
    side: slice
    curb: slice
    road: slice
    verge: slice

    def yy(self, r: slice) -> np.ndarray:
        """Pixel-centre rows of band ``r`` in canvas coordinates, as a column."""
        return np.arange(r.start + self.y0, r.stop + self.y0, dtype=np.float32)[:, None] + 0.5


def _bands(layout: PlaceLayout, y0: int, h: int) -> _Bands:
    def rows(a: float, b: float) -> slice:
        """Rows (relative to y0) whose pixel centres lie in [a, b)."""
        i0 = min(max(int(np.ceil(a - 0.5)), y0), h)
        i1 = min(max(int(np.ceil(b - 0.5)), i0), h)
        return slice(i0 - y0, i1 - y0)

    return _Bands(
        y0,
        lawn=rows(layout.y_base, layout.y_lawn_end),
        side=rows(layout.y_lawn_end, layout.y_curb),
        curb=rows(layout.y_curb, layout.y_curb_end),
        road=rows(layout.y_curb_end, layout.y_verge),
        verge=rows(layout.y_verge, h + 1.0),
    )


def draw_ground(
    p: Painter,
    world: World,
    layout: PlaceLayout,
    assets: PlaceAssets,
    ctx: SeasonCtx,
    rng: np.random.Generator,
) -> None:
    """Lawn, sidewalk slabs, curb, road with lane markings and the verge, with season cover.

    The bands are row ranges, so each is textured on its own rows only.
    """
    st = ctx.style
    u = world.u
    y0 = max(int(np.floor(layout.y_base)), 0)
    if y0 >= p.h:
        return
    ground = p.img[y0:]
    xx = np.arange(p.w, dtype=np.float32)[None, :] + 0.5
    bands = _bands(layout, y0, p.h)
    tex = assets.ground[y0:]
    grain = assets.grain[y0:]
    grass_rgb = np.asarray(st.grass_rgb, np.float32)
    for r in (bands.lawn, bands.verge):
        ground[r] = grass_rgb * ((0.7 + 0.5 * tex[r]) * (0.85 + 0.3 * grain[r]))[..., None]
    _sidewalk(ground, layout, bands, xx, tex, grain, u)
    _curb(ground, layout, bands, grain)
    _road(ground, layout, bands, xx, tex, grain, assets.snow[y0:], u)
    if st.ground_snow > 0 or st.pavement_snow > 0:
        _snow_cover(ground, assets, st, bands, grain, rng, u)
    if st.fallen_leaves > 0:
        _fallen_leaves(ground, layout, st, y0, tex, grain, rng, u)
    p.lab[y0:] = 255


def _sidewalk(
    ground: np.ndarray,
    layout: PlaceLayout,
    bands: _Bands,
    xx: np.ndarray,
    tex: np.ndarray,
    grain: np.ndarray,
    u: float,
) -> None:
    """Concrete slabs; joints along and across the street, in perspective."""
    side = bands.side
    if side.stop <= side.start:
        return
    dy = np.maximum(bands.yy(side) - layout.y_hor, 1.0)
    slab = 0.33 * layout.paving
    jl = ((xx - layout.vx) / dy / slab) % 1.0 < (1.0 / dy) / slab
    jd = (u / dy / layout.paving) % 1.0 < (u / dy**2) / layout.paving
    g = (0.82 + 0.3 * tex[side]) * (0.92 + 0.16 * grain[side])
    g = np.where(jl | jd, g * 0.72, g)
    ground[side] = np.array([0.64, 0.63, 0.6], np.float32) * g[..., None]


def _curb(ground: np.ndarray, layout: PlaceLayout, bands: _Bands, grain: np.ndarray) -> None:
    """A bright top face over a darker front face."""
    curb = bands.curb
    if curb.stop <= curb.start:
        return
    cmid = layout.y_curb + 0.45 * (layout.y_curb_end - layout.y_curb)
    face = np.where(bands.yy(curb) < cmid, np.float32(0.74), np.float32(0.5))
    ground[curb] = (face * (0.9 + 0.2 * grain[curb]))[..., None] * np.ones(3, np.float32)


def _road(
    ground: np.ndarray,
    layout: PlaceLayout,
    bands: _Bands,
    xx: np.ndarray,
    tex: np.ndarray,
    grain: np.ndarray,
    snow: np.ndarray,
    u: float,
) -> None:
    """Asphalt with tar patches and a dashed lane marking."""
    road = bands.road
    if road.stop <= road.start:
        return
    yy = bands.yy(road)
    dy = np.maximum(yy - layout.y_hor, 1.0)
    g = (0.8 + 0.35 * tex[road]) * (0.85 + 0.3 * grain[road])
    g = np.where(snow[road] > 1.1, g * 0.82, g)
    lane_half = max(0.006 * u * depth_scale(layout, layout.y_lane, u), 0.6)
    lane = (np.abs(yy - layout.y_lane) < lane_half) & (((xx - layout.vx) / dy / 1.8) % 1.0 < 0.55)
    col = np.array([0.32, 0.32, 0.33], np.float32) * g[..., None]
    lane_col = np.array([0.82, 0.7, 0.25] if layout.lane_yellow else [0.85, 0.85, 0.82], np.float32)
    ground[road] = np.where(lane[..., None], lane_col * (0.85 + 0.2 * grain[road])[..., None], col)


def _snow_cover(
    ground: np.ndarray,
    assets: PlaceAssets,
    st: SeasonStyle,
    bands: _Bands,
    grain: np.ndarray,
    rng: np.random.Generator,
    u: float,
) -> None:
    """Snow on the grass bands, slush on the pavement, snow on the curb."""
    hgt, w = ground.shape[:2]
    z = assets.snow[bands.y0 :] + 0.5 * standardise(smooth_fbm(rng, hgt, w, 0.05 * u, octaves=3))
    snow_col = np.array([0.9, 0.92, 0.96], np.float32)

    def cover(r: slice, m: np.ndarray, col_gain: float) -> None:
        c = snow_col * (col_gain * (0.9 + 0.12 * grain[r]))[..., None]
        ground[r] += (c - ground[r]) * m[..., None]

    if st.ground_snow > 0:
        for r in (bands.lawn, bands.verge):
            cover(r, coverage_mask(z[r], st.ground_snow, softness=0.5), 1.0)
    if st.pavement_snow > 0:
        # Slush on the road follows the tyre tracks (streaks along the street); sidewalks are patchy.
        zs = z * 0.6 + standardise(assets.streak[bands.y0 :]) * 0.8
        cover(bands.side, coverage_mask(zs[bands.side], st.pavement_snow, softness=0.6), 0.97)
        cover(bands.road, coverage_mask(zs[bands.road], st.pavement_snow, softness=0.6), 0.82)
        cover(bands.curb, coverage_mask(z[bands.curb], min(st.pavement_snow * 1.8, 1.0), 0.5), 0.97)


def _fallen_leaves(
    ground: np.ndarray,
    layout: PlaceLayout,
    st: SeasonStyle,
    y0: int,
    tex: np.ndarray,
    grain: np.ndarray,
    rng: np.random.Generator,
    u: float,
) -> None:
    """Scattered leaf pixels, denser on the grass than on the pavement."""
    hgt, w = ground.shape[:2]
    yy = np.arange(y0, y0 + hgt, dtype=np.float32)[:, None] + 0.5
    grassy = (yy < layout.y_lawn_end) | (yy >= layout.y_verge)
    density = st.fallen_leaves * np.where(grassy, 0.35, 0.08)
    # More leaves pile up against the curb.
    density = density + st.fallen_leaves * 0.3 * np.exp(-np.abs(yy - layout.y_curb_end) / (0.02 * u))
    leaves = rng.random((hgt, w), dtype=np.float32) < density
    lc = np.where(
        (tex > 0.5)[..., None],
        np.asarray(st.foliage_rgb, np.float32),
        np.asarray(st.foliage_alt_rgb, np.float32),
    )
    lc = lc * (0.6 + 0.5 * grain)[..., None]
    ground[leaves] = lc[leaves]
