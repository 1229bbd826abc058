"""The backdrop of a place: sky with clouds, the distant tree line, and the distance haze."""

from __future__ import annotations

import numpy as np

from lcdicd_zoo.data.synthetic.assets import PlaceAssets
from lcdicd_zoo.data.synthetic.config import SeasonStyle
from lcdicd_zoo.data.synthetic.layout import PlaceLayout
from lcdicd_zoo.data.synthetic.noise import coverage_mask, fbm, smooth_fbm, standardise
from lcdicd_zoo.data.synthetic.painter import Painter
from lcdicd_zoo.data.synthetic.world import World


def draw_sky(
    p: Painter, world: World, layout: PlaceLayout, st: SeasonStyle, rng: np.random.Generator
) -> None:
    """The sky down to the base line: a zenith-to-horizon gradient under the season's cloud cover."""
    rows = int(np.ceil(layout.y_base)) + 1
    rows = min(rows, p.h)
    t = (np.arange(rows, dtype=np.float32) / max(layout.y_base, 1.0))[:, None, None]
    top, hor = np.asarray(st.sky_top_rgb, np.float32), np.asarray(st.sky_horizon_rgb, np.float32)
    sky = top + (hor - top) * np.clip(t, 0, 1) ** 0.8
    sky = np.broadcast_to(sky, (rows, p.w, 3)).copy()
    cloud = standardise(smooth_fbm(rng, rows, p.w, 0.22 * world.u, octaves=5, aspect=2.5))
    cover = coverage_mask(cloud, st.cloud_cover, softness=1.2)
    shade = smooth_fbm(rng, rows, p.w, 0.08 * world.u, octaves=3, aspect=2.0)
    ccol = np.asarray(st.sky_horizon_rgb, np.float32) * 0.35 + 0.62
    clouds = ccol * (0.78 + 0.35 * shade)[..., None]
    a = (cover * 0.92)[..., None]
    p.img[:rows] = sky * (1 - a) + clouds * a


def draw_treeline(
    p: Painter,
    world: World,
    layout: PlaceLayout,
    assets: PlaceAssets,
    st: SeasonStyle,
    rng: np.random.Generator,
) -> None:
    """The distant tree line: a hazy band along the base line, with the season's foliage colour."""
    u = world.u
    y1 = int(np.ceil(layout.y_base)) + 1
    top = layout.y_base - assets.treeline * u
    y0 = max(int(np.floor(top.min())), 0)
    yy = np.arange(y0, y1, dtype=np.float32)[:, None]
    m = yy >= top[None, :]
    d = st.foliage_density
    bare = np.array([0.42, 0.38, 0.35], np.float32)
    leaf = np.asarray(st.foliage_rgb, np.float32) * 0.8
    col = bare + (leaf - bare) * min(1.0, d * 1.2)
    tex = assets.wall[y0:y1] * 0.5 + fbm(rng, y1 - y0, p.w, 0.02 * u, octaves=2) * 0.5
    c = col * (0.7 + 0.6 * tex)[..., None]
    if st.branch_snow > 0:
        c = c + (0.9 - c) * (st.branch_snow * 0.45 * (tex > 0.5))[..., None]
    hor = np.asarray(st.sky_horizon_rgb, np.float32)
    c = c * 0.6 + hor * 0.4  # atmospheric perspective
    region = p.img[y0:y1]
    region[m] = c[m]


def apply_haze(p: Painter, layout: PlaceLayout, st: SeasonStyle) -> None:
    """Distance haze: strongest at the façades, fading towards the bottom of the frame."""
    if st.haze <= 0:
        return
    yy = np.arange(p.h, dtype=np.float32)
    w = np.where(
        yy < layout.y_base,
        0.55,
        0.55 * np.clip(1.0 - (yy - layout.y_base) / (p.h - layout.y_base + 1.0), 0, 1) ** 2,
    )
    a = (st.haze * w)[:, None, None].astype(np.float32)
    hor = np.asarray(st.sky_horizon_rgb, np.float32)
    p.img[:] = p.img * (1 - a) + hor * a
