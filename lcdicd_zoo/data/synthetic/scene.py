"""The world: shared style palettes, per-place street layouts, and the static scene renderer.

A place is a frontal street view in a canonical canvas (``canvas_scale`` times the output size): sky,
a distant tree line, façades with window grids and doors, a lawn, a paved sidewalk, a curb, a road
and an optional grass verge, plus trees, lamp posts, signs, benches, bins and fences. Sizes are in
units of the canvas height ``u``; things standing on the ground scale with their depth (row).
Everything structural is drawn from ``(seed, place)``; only appearance depends on the session.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from lcdicd_zoo.data.synthetic.config import RGB, SeasonStyle, SyntheticConfig
from lcdicd_zoo.data.synthetic.noise import (
    NO_SESSION,
    Purpose,
    coverage_mask,
    fbm,
    rng_for,
    smooth_fbm,
    standardise,
    value_noise,
)
from lcdicd_zoo.data.synthetic.painter import Painter

HORIZON_ABOVE_BASE = 0.12  # the horizon lies this far (in u) above the façades' base line
REFERENCE_ROW = 0.8  # the row (in u) where ground objects have their nominal size


# ------------------------------------------------------------------------------------------ styles


@dataclass(frozen=True)
class BuildingStyle:
    kind: str  # "brick", "concrete", "glass", "stucco"
    wall_rgb: RGB
    trim_rgb: RGB
    glass_rgb: RGB
    door_rgb: RGB
    floor_h: float  # u
    ground_floor_h: float  # u
    win_pitch: float  # u
    win_w: float  # fraction of the pitch
    win_h: float  # fraction of the floor height
    brick_h: float  # u
    blinds: float  # fraction of windows with light blinds


@dataclass(frozen=True)
class TreeStyle:
    kind: str  # "round", "oval", "conifer"
    trunk_rgb: RGB
    crown_w: float  # crown half-width / tree height
    crown_h: float  # crown half-height / tree height
    tint: RGB  # multiplies the season's leaf colours (species variation)
    flowering: bool  # white-pink blossom in spring


_WALLS = {
    "brick": [(0.55, 0.27, 0.2), (0.62, 0.36, 0.26), (0.68, 0.55, 0.4), (0.5, 0.3, 0.25)],
    "concrete": [(0.66, 0.65, 0.62), (0.55, 0.55, 0.54), (0.72, 0.7, 0.64)],
    "glass": [(0.3, 0.44, 0.5), (0.35, 0.42, 0.46), (0.28, 0.38, 0.36)],
    "stucco": [(0.85, 0.8, 0.68), (0.78, 0.74, 0.66), (0.82, 0.76, 0.6), (0.7, 0.72, 0.74)],
}


def _jitter(rng: np.random.Generator, rgb: RGB, amount: float) -> RGB:
    v = np.clip(np.asarray(rgb) * (1.0 + rng.uniform(-amount, amount, 3)), 0.0, 1.0)
    return (float(v[0]), float(v[1]), float(v[2]))


def _pick(rng: np.random.Generator, options: list) -> object:
    return options[int(rng.integers(len(options)))]


def make_palette(cfg: SyntheticConfig) -> tuple[tuple[BuildingStyle, ...], tuple[TreeStyle, ...]]:
    """The world's shared building and tree styles (few, so that different places look alike)."""
    return _palette(cfg.seed, cfg.n_building_styles, cfg.n_tree_styles)


@lru_cache(maxsize=16)
def _palette(seed: int, nb: int, nt: int) -> tuple[tuple[BuildingStyle, ...], tuple[TreeStyle, ...]]:
    rng = rng_for(seed, 0, NO_SESSION, Purpose.PALETTE)
    kinds = ["brick", "concrete", "glass", "stucco"]
    bstyles = []
    for i in range(nb):
        kind = kinds[i % 4] if i < 4 else str(_pick(rng, kinds))
        glass = kind == "glass"
        bstyles.append(
            BuildingStyle(
                kind=kind,
                wall_rgb=_jitter(rng, _pick(rng, _WALLS[kind]), 0.08),
                trim_rgb=_jitter(
                    rng, _pick(rng, [(0.85, 0.84, 0.8), (0.3, 0.3, 0.32), (0.6, 0.58, 0.55)]), 0.05
                ),
                glass_rgb=_jitter(
                    rng, _pick(rng, [(0.2, 0.27, 0.33), (0.16, 0.2, 0.24), (0.25, 0.32, 0.3)]), 0.1
                ),
                door_rgb=_jitter(
                    rng, _pick(rng, [(0.35, 0.22, 0.15), (0.2, 0.25, 0.3), (0.5, 0.15, 0.12)]), 0.1
                ),
                floor_h=float(rng.uniform(0.065, 0.09)),
                ground_floor_h=float(rng.uniform(0.1, 0.13)),
                win_pitch=float(rng.uniform(0.05, 0.085)) if not glass else float(rng.uniform(0.04, 0.06)),
                win_w=float(rng.uniform(0.45, 0.7)) if not glass else 0.92,
                win_h=float(rng.uniform(0.45, 0.65)) if not glass else 0.9,
                brick_h=float(rng.uniform(0.0075, 0.011)),
                blinds=float(rng.uniform(0.05, 0.35)),
            )
        )
    tkinds = ["round", "oval", "conifer", "round"]
    tstyles = []
    for i in range(nt):
        kind = tkinds[i % 4] if i < 4 else str(_pick(rng, ["round", "oval", "conifer"]))
        cw, ch = {"round": (0.36, 0.32), "oval": (0.24, 0.4), "conifer": (0.22, 0.45)}[kind]
        tstyles.append(
            TreeStyle(
                kind=kind,
                trunk_rgb=_jitter(rng, (0.3, 0.24, 0.2), 0.15),
                crown_w=cw * float(rng.uniform(0.85, 1.15)),
                crown_h=ch * float(rng.uniform(0.85, 1.15)),
                tint=_jitter(rng, (1.0, 1.0, 1.0), 0.12),
                flowering=bool(kind != "conifer" and rng.random() < 0.4),
            )
        )
    return tuple(bstyles), tuple(tstyles)


# ------------------------------------------------------------------------------------------ layout


@dataclass(frozen=True)
class Building:
    x0: float
    x1: float
    y_top: float
    style: int
    doors: tuple[tuple[float, float], ...]
    sign: bool
    tint: float  # per-building brightness variation of the shared style


@dataclass(frozen=True)
class Tree:
    x: float
    y: float  # base row
    height: float  # px
    style: int
    branches: tuple[tuple[float, float, float, float, float], ...]  # x0, y0, x1, y1, thickness


@dataclass(frozen=True)
class Hedge:
    """A clipped hedge along the façades: deciduous ones follow the season, evergreen ones do not."""

    x0: float
    x1: float
    y: float  # base row
    height: float  # px
    evergreen: bool


@dataclass(frozen=True)
class Prop:
    """A never-changing piece of street furniture."""

    kind: str  # lamp, sign, bench, bin, bollards, hydrant, rack
    x: float
    y: float
    scale: float  # depth scale at y
    color: RGB
    variant: int


@dataclass(frozen=True)
class Fence:
    x0: float
    x1: float
    y: float
    height: float
    color: RGB


@dataclass(frozen=True)
class Slot:
    """A position that may hold a changing object. ``y`` is the base row (façade: the centre row)."""

    index: int
    kind: str  # "road", "sidewalk", "facade"
    x: float
    y: float
    scale: float  # depth scale (1 for façade slots)


@dataclass(frozen=True)
class PlaceLayout:
    place: int
    y_base: float
    y_hor: float
    y_lawn_end: float
    y_curb: float
    y_curb_end: float
    y_verge: float
    y_lane: float
    vx: float  # vanishing column of the ground's converging lines
    buildings: tuple[Building, ...]
    trees: tuple[Tree, ...]
    hedges: tuple[Hedge, ...]
    props: tuple[Prop, ...]
    fences: tuple[Fence, ...]
    slots: tuple[Slot, ...]
    lamp_color: RGB
    paving: float  # slab size factor
    lane_yellow: bool


def depth_scale(layout: PlaceLayout, y: float, u: float | None = None) -> float:
    """Image-size factor of an object standing at row ``y`` (1 at the reference row)."""
    u = u if u is not None else (layout.y_base - layout.y_hor) / HORIZON_ABOVE_BASE
    return float((y - layout.y_hor) / (REFERENCE_ROW * u - layout.y_hor))


@dataclass(frozen=True)
class World:
    """Derived constants shared by every place of one config."""

    cfg: SyntheticConfig
    w: int
    h: int
    wc: int
    hc: int
    u: float
    building_styles: tuple[BuildingStyle, ...]
    tree_styles: tuple[TreeStyle, ...]

    @property
    def visible_x(self) -> tuple[float, float]:
        m = (self.wc - self.w) / 2.0
        return m, self.wc - m


def make_world(cfg: SyntheticConfig) -> World:
    w, h = cfg.image_width, cfg.image_height
    wc, hc = int(round(w * cfg.canvas_scale)), int(round(h * cfg.canvas_scale))
    bs, ts = make_palette(cfg)
    return World(cfg, w, h, wc, hc, float(hc), bs, ts)


def sample_layout(world: World, place: int) -> PlaceLayout:
    """The structure of a place (identical in every session)."""
    from lcdicd_zoo.data.synthetic.objects import slot_footprint

    cfg = world.cfg
    rng = rng_for(cfg.seed, place, NO_SESSION, Purpose.LAYOUT)
    u, wc = world.u, world.wc
    y_base = u * float(rng.uniform(0.49, 0.56))
    y_hor = y_base - HORIZON_ABOVE_BASE * u
    lawn = rng.random() < 0.55
    y_lawn_end = y_base + (u * float(rng.uniform(0.025, 0.05)) if lawn else 0.0)
    y_curb = y_base + u * float(rng.uniform(0.13, 0.17))
    y_curb_end = y_curb + 0.012 * u
    y_verge = u * float(rng.uniform(0.94, 0.98)) if rng.random() < 0.5 else u + 1.0
    y_lane = y_curb_end + (min(y_verge, u) - y_curb_end) * float(rng.uniform(0.45, 0.65))
    vx = wc / 2 + u * float(rng.uniform(-0.3, 0.3))

    def scale(y: float) -> float:
        return float((y - y_hor) / (REFERENCE_ROW * u - y_hor))

    # Façades: a run of buildings with the odd gap (sky and distant trees show through).
    buildings: list[Building] = []
    x = -u * float(rng.uniform(0.0, 0.3))
    while x < wc:
        if buildings and rng.random() < 0.2:
            x += u * float(rng.uniform(0.05, 0.25))
            continue
        bw = u * float(rng.uniform(0.3, 0.9))
        height = u * float(rng.uniform(0.2, 0.46))
        style = int(rng.integers(cfg.n_building_styles))
        doors = []
        for _ in range(int(rng.integers(0, 3))):
            dw = u * float(rng.uniform(0.04, 0.07))
            dx = x + float(rng.uniform(0.1, 0.9)) * bw
            doors.append((dx - dw / 2, dx + dw / 2))
        sign = bool(rng.random() < 0.35)
        buildings.append(
            Building(x, x + bw, y_base - height, style, tuple(doors), sign, float(rng.uniform(0.92, 1.08)))
        )
        x += bw + u * float(rng.uniform(0.0, 0.03))

    # Trees stand on the lawn / the back of the sidewalk.
    trees: list[Tree] = []
    for _ in range(int(rng.integers(1, 5))):
        tx = float(rng.uniform(0, wc))
        ty = y_base + u * float(rng.uniform(0.008, 0.035))
        th = u * float(rng.uniform(0.65, 1.05)) * scale(ty)
        st = int(rng.integers(cfg.n_tree_styles))
        trees.append(Tree(tx, ty, th, st, _branches(rng, tx, ty, th, world.tree_styles[st])))

    hedges: list[Hedge] = []
    for _ in range(int(rng.integers(0, 3))):
        hx0 = float(rng.uniform(-0.1, 0.9)) * wc
        hy = y_base + u * float(rng.uniform(0.004, 0.012))
        hedges.append(
            Hedge(
                hx0,
                hx0 + u * float(rng.uniform(0.15, 0.6)),
                hy,
                u * float(rng.uniform(0.03, 0.05)),
                bool(rng.random() < 0.35),
            )
        )

    props: list[Prop] = []
    vis0, vis1 = world.visible_x
    for _ in range(int(rng.integers(0, cfg.objects.static_clutter_max + 1))):
        kind = str(_pick(rng, ["lamp", "lamp", "sign", "bench", "bin", "bollards", "hydrant", "rack"]))
        px = float(rng.uniform(vis0 - 0.1 * u, vis1 + 0.1 * u))
        if kind in ("lamp", "sign", "bollards", "hydrant"):
            py = y_curb - u * float(rng.uniform(0.0, 0.012))
        else:
            py = float(rng.uniform(y_lawn_end + 0.02 * u, y_curb - 0.01 * u))
        color = _jitter(
            rng, _pick(rng, [(0.2, 0.22, 0.2), (0.15, 0.25, 0.2), (0.35, 0.3, 0.25), (0.45, 0.45, 0.47)]), 0.1
        )
        props.append(Prop(kind, px, py, scale(py), color, int(rng.integers(4))))

    fences: list[Fence] = []
    if lawn and rng.random() < 0.5:
        f0 = float(rng.uniform(-0.2, 0.5)) * wc
        f1 = f0 + float(rng.uniform(0.3, 0.9)) * wc
        fy = y_lawn_end
        color = _jitter(rng, _pick(rng, [(0.12, 0.13, 0.12), (0.45, 0.35, 0.25), (0.6, 0.6, 0.6)]), 0.1)
        fences.append(Fence(f0, f1, fy, u * 0.07 * scale(fy), color))

    # Slots: same-kind slots never overlap (their widest possible object is used as footprint).
    slots: list[Slot] = []
    oc = cfg.objects
    spans: dict[str, list[tuple[float, float]]] = {"road": [], "sidewalk": [], "facade": []}
    counts = {
        "road": int(rng.integers(oc.road_slots_min, oc.road_slots_max + 1)),
        "sidewalk": int(rng.integers(oc.sidewalk_slots_min, oc.sidewalk_slots_max + 1)),
        "facade": int(rng.integers(oc.facade_slots_min, oc.facade_slots_max + 1)),
    }
    wide = [b for b in buildings if min(b.x1, vis1) - max(b.x0, vis0) > 0.2 * u]
    for kind in ("road", "sidewalk", "facade"):
        for _ in range(counts[kind]):
            for _attempt in range(12):
                a, b, c = (float(v) for v in rng.random(3))
                if kind == "road":
                    y = (
                        y_curb_end
                        + 0.05 * u
                        + a * (min(0.91 * u, y_verge - 0.005 * u) - y_curb_end - 0.05 * u)
                    )
                    s = scale(y)
                    x = vis0 + 0.06 * u + b * (vis1 - vis0 - 0.12 * u)
                elif kind == "sidewalk":
                    y = y_lawn_end + 0.02 * u + a * (y_curb - 0.01 * u - y_lawn_end - 0.02 * u)
                    s = scale(y)
                    x = vis0 + 0.04 * u + b * (vis1 - vis0 - 0.08 * u)
                else:
                    if not wide:
                        break
                    bld = wide[int(c * len(wide)) % len(wide)]
                    lo, hi = max(bld.x0, vis0) + 0.06 * u, min(bld.x1, vis1) - 0.06 * u
                    if hi <= lo:
                        continue
                    x = lo + b * (hi - lo)
                    y = y_base - u * (0.05 + 0.03 * a)
                    s = 1.0
                    if any(d0 - 0.05 * u < x < d1 + 0.05 * u for d0, d1 in bld.doors):
                        continue
                half = 0.5 * slot_footprint(kind, s, u, oc.size_scale)
                if all(x + half <= s0 or x - half >= s1 for s0, s1 in spans[kind]):
                    spans[kind].append((x - half, x + half))
                    slots.append(Slot(len(slots), kind, x, y, s))
                    break

    lamp = _jitter(rng, (0.25, 0.27, 0.26), 0.2)
    return PlaceLayout(
        place=place,
        y_base=y_base,
        y_hor=y_hor,
        y_lawn_end=y_lawn_end,
        y_curb=y_curb,
        y_curb_end=y_curb_end,
        y_verge=y_verge,
        y_lane=y_lane,
        vx=vx,
        buildings=tuple(buildings),
        trees=tuple(trees),
        hedges=tuple(hedges),
        props=tuple(props),
        fences=tuple(fences),
        slots=tuple(slots),
        lamp_color=lamp,
        paving=float(rng.uniform(0.8, 1.3)),
        lane_yellow=bool(rng.random() < 0.4),
    )


def _branches(rng: np.random.Generator, x: float, y: float, height: float, st: TreeStyle):
    """Recursive branch segments of a deciduous tree (drawn when the crown is sparse)."""
    if st.kind == "conifer":
        return ()
    trunk_h = 0.38 * height
    t0 = max(0.05 * height, 1.0)
    segs: list[tuple[float, float, float, float, float]] = []
    stack = []
    top = (x, y - trunk_h)
    reach = st.crown_h * height * 1.1
    for _ in range(int(rng.integers(3, 5))):
        ang = float(rng.uniform(-0.9, 0.9))
        stack.append((top[0], top[1], ang, reach * float(rng.uniform(0.55, 0.75)), t0 * 0.7, 0))
    rx, ry = st.crown_w * height, st.crown_h * height
    cx, cy = x, y - trunk_h - 0.85 * ry
    while stack:
        bx, by, ang, length, thick, depth = stack.pop()
        ang = float(np.clip(ang, -1.3, 1.3))  # twigs do not grow downwards
        ex = bx + np.sin(ang) * length * (st.crown_w / st.crown_h) * 1.3
        ey = by - np.cos(ang) * length
        # Keep every branch inside the crown's ellipse, so bare and leafy trees have the same outline.
        r = np.hypot((ex - cx) / rx, (ey - cy) / ry)
        if r > 0.92:
            ex, ey = cx + (ex - cx) * 0.92 / r, cy + (ey - cy) * 0.92 / r
        segs.append((bx, by, float(ex), float(ey), thick))
        if depth < 2:
            for sgn in (-1.0, 1.0):
                na = ang + sgn * float(rng.uniform(0.3, 0.7))
                stack.append(
                    (float(ex), float(ey), na, length * float(rng.uniform(0.5, 0.7)), thick * 0.6, depth + 1)
                )
    return tuple(segs)


# ------------------------------------------------------------------------------------------ assets


@dataclass
class PlaceAssets:
    """Session-independent texture fields of one place (computed once, reused for every season)."""

    wall: np.ndarray
    stain: np.ndarray
    ground: np.ndarray
    grain: np.ndarray
    snow: np.ndarray
    streak: np.ndarray
    treeline: np.ndarray  # per-column height of the distant tree line, in u
    crowns: dict[int, np.ndarray] = field(default_factory=dict)


def make_assets(world: World, layout: PlaceLayout) -> PlaceAssets:
    rng = rng_for(world.cfg.seed, layout.place, NO_SESSION, Purpose.PLACE_TEXTURE)
    hc, wc, u = world.hc, world.wc, world.u
    wall = fbm(rng, hc, wc, 0.08 * u, octaves=4)
    stain = fbm(rng, hc, wc, 0.12 * u, octaves=3, aspect=0.2)
    ground = fbm(rng, hc, wc, 0.06 * u, octaves=4, aspect=2.5)
    grain = value_noise(rng, hc, wc, 1.3)
    snow = standardise(fbm(rng, hc, wc, 0.1 * u, octaves=4, aspect=2.0))
    streak = fbm(rng, hc, wc, 0.05 * u, octaves=3, aspect=6.0)
    treeline = 0.03 + 0.09 * fbm(rng, 1, wc, 0.08 * u, octaves=3)[0]
    return PlaceAssets(wall, stain, ground, grain, snow, streak, treeline)


# ------------------------------------------------------------------------------------------ render


@dataclass(frozen=True)
class SeasonCtx:
    """What the renderer needs to know about the session being drawn."""

    name: str
    style: SeasonStyle
    sun: float  # +1 / -1: side to which shadows fall
    rng_seed: tuple[int, ...]  # (seed, place, session code): base of per-element streams


def _smooth(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def draw_sky(
    p: Painter, world: World, layout: PlaceLayout, st: SeasonStyle, rng: np.random.Generator
) -> None:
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


def draw_building(
    p: Painter, world: World, layout: PlaceLayout, b: Building, assets: PlaceAssets, ctx: SeasonCtx
) -> None:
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
    stain = assets.stain[iy0:iy1, ix0:ix1]
    wall = np.asarray(st.wall_rgb, np.float32) * (b.tint * (0.86 + 0.28 * tex))[..., None]
    wall = wall * (0.92 + 0.16 * stain)[..., None]
    # Slightly lighter at the top (sky light), darker near the ground (ambient occlusion).
    vert = 1.04 - 0.1 * ((yy - b.y_top) / max(layout.y_base - b.y_top, 1.0))
    wall = wall * vert[..., None]
    trim = np.asarray(st.trim_rgb, np.float32)
    px = 1.0  # one pixel, the thinnest visible line
    if st.kind == "brick":
        bh = max(st.brick_h * u, 2.5)
        bw = bh * 2.6
        row = np.floor((layout.y_base - yy) / bh)
        off = (row % 2) * bw * 0.5
        col = np.floor((xx - b.x0 + off) / bw)
        jit = ((row * 73.0 + col * 37.0) % 17.0) / 17.0 - 0.5
        wall = wall * (1.0 + 0.12 * jit)[..., None]
        mortar = (((layout.y_base - yy) % bh) < max(0.18 * bh, 0.6)) | (
            ((xx - b.x0 + off) % bw) < max(0.12 * bw, 0.6)
        )
        wall[mortar] = wall[mortar] * 0.55 + 0.35
    elif st.kind == "concrete":
        pw = st.win_pitch * u * 2.0
        joint = (((xx - b.x0) % pw) < px) | (((layout.y_base - yy) % (st.floor_h * u)) < px)
        wall[joint] *= 0.8
    # Window grid.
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
    # Glass reflects the session's sky; each window has its own blinds / interior brightness.
    hor = np.asarray(sty.sky_horizon_rgb, np.float32)
    glass_base = np.asarray(st.glass_rgb, np.float32) * 0.7 + hor * 0.3
    wrel = np.clip((fy - sill) / max(wh, 1.0), 0, 1)
    cell = (cidx * 13.0 + fidx * 7.0 + b.style * 3.0 + layout.place) % 11.0 / 11.0
    wrel, cell = np.broadcast_to(wrel, window.shape), np.broadcast_to(cell, window.shape)
    wv, cv = wrel[window], cell[window]
    glass = glass_base * (0.75 + 0.5 * wv + 0.25 * (cv - 0.5))[:, None]
    blinds = (cv < st.blinds) & (wv > 0.45)
    glass[blinds] = np.array([0.78, 0.74, 0.64], np.float32) * (0.8 + 0.2 * wv[blinds])[:, None]
    if ww > 5:
        glass[(np.abs(np.broadcast_to(fx, window.shape)[window] - pitch / 2) < 0.5)] = trim * 0.9
    wall[window] = glass
    wall[frame] = trim * (0.9 + 0.2 * tex[frame])[:, None]
    if sty.branch_snow > 0.2:
        # Snow lies on the sills (just below each window) and ledges.
        sill_band = (
            in_grid & frame_x & (fy >= sill - frame_t - max(0.004 * u, 0.8)) & (fy < sill - frame_t * 0.2)
        )
        wall[sill_band] = 0.93
    # Cornice / roof edge.
    cor = yy < b.y_top + max(0.012 * u, 1.5)
    wall[np.broadcast_to(cor, window.shape)] = trim * 0.95
    # Ground floor: a plinth, doors and, on some façades, a sign band.
    plinth = yy > layout.y_base - max(0.012 * u, 1.0)
    wall[np.broadcast_to(plinth, window.shape)] *= 0.65
    if b.sign:
        # A shop / department sign: a plate with a row of letter blocks.
        sc = b.x0 + bw_px * (0.3 + 0.4 * ((layout.place * 7 + b.style) % 5) / 4.0)
        half = min(0.12 * u, 0.3 * bw_px)
        sy = layout.y_base - gf + 0.004 * u
        band = (np.abs(yy - sy) < 0.014 * u) & (np.abs(xx - sc) < half)
        letters = (((xx - sc + half) % (0.016 * u)) < 0.011 * u) & (np.abs(yy - sy) < 0.006 * u)
        letters = letters & (np.abs(xx - sc) < half - 0.012 * u)
        sign_col = np.asarray(st.door_rgb, np.float32) * 0.9
        ink = np.float32(0.92) if sign_col.mean() < 0.5 else np.float32(0.1)
        wall[band] = sign_col
        wall[band & letters] = ink
    for d0, d1 in b.doors:
        door = (xx >= d0) & (xx < d1) & (yy > layout.y_base - 0.1 * u)
        dframe = (xx >= d0 - frame_t) & (xx < d1 + frame_t) & (yy > layout.y_base - 0.1 * u - frame_t) & ~door
        dglass = np.abs(xx - (d0 + d1) / 2) < (d1 - d0) * 0.3
        dglass = dglass & (yy > layout.y_base - 0.09 * u) & (yy < layout.y_base - 0.045 * u)
        wall[door] = np.asarray(st.door_rgb, np.float32) * (0.9 + 0.2 * tex[door])[:, None]
        wall[door & dglass] = glass_base * 0.9
        wall[dframe] = trim * 0.8
    p.img[iy0:iy1, ix0:ix1] = wall
    p.lab[iy0:iy1, ix0:ix1] = 255
    if sty.branch_snow > 0.2:
        # Snow on the roof edge, with a ragged top.
        sh = max(0.01 * u * sty.branch_snow, 1.0)
        sy0 = max(int(np.floor(b.y_top - sh)) - 1, 0)
        sy1 = max(int(np.ceil(b.y_top)) + 1, 0)
        if sy1 > sy0:
            ys = np.arange(sy0, sy1, dtype=np.float32)[:, None] + 0.5
            rag = (assets.grain[sy0:sy1, ix0:ix1] - 0.5) * sh
            m = (ys > b.y_top - sh + rag) & (ys < b.y_top + 1)
            reg = p.img[sy0:sy1, ix0:ix1]
            reg[m] = np.array([0.92, 0.93, 0.95], np.float32)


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
    hgt = p.h - y0
    xx = np.arange(p.w, dtype=np.float32)[None, :] + 0.5

    def rows(a: float, b: float) -> slice:
        """Rows (relative to y0) whose pixel centres lie in [a, b)."""
        i0 = min(max(int(np.ceil(a - 0.5)), y0), p.h)
        i1 = min(max(int(np.ceil(b - 0.5)), i0), p.h)
        return slice(i0 - y0, i1 - y0)

    def yy_of(r: slice) -> np.ndarray:
        return np.arange(r.start + y0, r.stop + y0, dtype=np.float32)[:, None] + 0.5

    tex = assets.ground[y0:]
    grain = assets.grain[y0:]
    grass_rgb = np.asarray(st.grass_rgb, np.float32)
    lawn, side = rows(layout.y_base, layout.y_lawn_end), rows(layout.y_lawn_end, layout.y_curb)
    curb, road = rows(layout.y_curb, layout.y_curb_end), rows(layout.y_curb_end, layout.y_verge)
    verge = rows(layout.y_verge, p.h + 1.0)
    for r in (lawn, verge):  # grass
        ground[r] = grass_rgb * ((0.7 + 0.5 * tex[r]) * (0.85 + 0.3 * grain[r]))[..., None]
    if side.stop > side.start:  # concrete slabs; joints along and across the street, in perspective
        dy = np.maximum(yy_of(side) - layout.y_hor, 1.0)
        slab = 0.33 * layout.paving
        jl = ((xx - layout.vx) / dy / slab) % 1.0 < (1.0 / dy) / slab
        jd = (u / dy / layout.paving) % 1.0 < (u / dy**2) / layout.paving
        g = (0.82 + 0.3 * tex[side]) * (0.92 + 0.16 * grain[side])
        g = np.where(jl | jd, g * 0.72, g)
        ground[side] = np.array([0.64, 0.63, 0.6], np.float32) * g[..., None]
    if curb.stop > curb.start:  # bright top face, darker front face
        cmid = layout.y_curb + 0.45 * (layout.y_curb_end - layout.y_curb)
        face = np.where(yy_of(curb) < cmid, np.float32(0.74), np.float32(0.5))
        ground[curb] = (face * (0.9 + 0.2 * grain[curb]))[..., None] * np.ones(3, np.float32)
    if road.stop > road.start:  # asphalt with tar patches and a dashed lane marking
        yy = yy_of(road)
        dy = np.maximum(yy - layout.y_hor, 1.0)
        g = (0.8 + 0.35 * tex[road]) * (0.85 + 0.3 * grain[road])
        g = np.where(assets.snow[y0:][road] > 1.1, g * 0.82, g)
        lane_half = max(0.006 * u * depth_scale(layout, layout.y_lane, u), 0.6)
        lane = (np.abs(yy - layout.y_lane) < lane_half) & (((xx - layout.vx) / dy / 1.8) % 1.0 < 0.55)
        col = np.array([0.32, 0.32, 0.33], np.float32) * g[..., None]
        lane_col = np.array([0.82, 0.7, 0.25] if layout.lane_yellow else [0.85, 0.85, 0.82], np.float32)
        ground[road] = np.where(lane[..., None], lane_col * (0.85 + 0.2 * grain[road])[..., None], col)

    if st.ground_snow > 0 or st.pavement_snow > 0:
        z = assets.snow[y0:] + 0.5 * standardise(smooth_fbm(rng, hgt, p.w, 0.05 * u, octaves=3))
        snow_col = np.array([0.9, 0.92, 0.96], np.float32)

        def cover(r: slice, m: np.ndarray, col_gain: float) -> None:
            c = snow_col * (col_gain * (0.9 + 0.12 * grain[r]))[..., None]
            ground[r] += (c - ground[r]) * m[..., None]

        if st.ground_snow > 0:
            for r in (lawn, verge):
                cover(r, coverage_mask(z[r], st.ground_snow, softness=0.5), 1.0)
        if st.pavement_snow > 0:
            # Slush on the road follows the tyre tracks (streaks along the street); sidewalks are patchy.
            zs = z * 0.6 + standardise(assets.streak[y0:]) * 0.8
            cover(side, coverage_mask(zs[side], st.pavement_snow, softness=0.6), 0.97)
            cover(road, coverage_mask(zs[road], st.pavement_snow, softness=0.6), 0.82)
            cover(curb, coverage_mask(z[curb], min(st.pavement_snow * 1.8, 1.0), 0.5), 0.97)
    if st.fallen_leaves > 0:
        yy = np.arange(y0, p.h, dtype=np.float32)[:, None] + 0.5
        grassy = (yy < layout.y_lawn_end) | (yy >= layout.y_verge)
        density = st.fallen_leaves * np.where(grassy, 0.35, 0.08)
        # More leaves pile up against the curb.
        density = density + st.fallen_leaves * 0.3 * np.exp(-np.abs(yy - layout.y_curb_end) / (0.02 * u))
        leaves = rng.random((hgt, p.w), dtype=np.float32) < density
        lc = np.where(
            (tex > 0.5)[..., None],
            np.asarray(st.foliage_rgb, np.float32),
            np.asarray(st.foliage_alt_rgb, np.float32),
        )
        lc = lc * (0.6 + 0.5 * grain)[..., None]
        ground[leaves] = lc[leaves]
    p.lab[y0:] = 255


# ----------------------------------------------------------------------------------- standing things


def draw_tree(
    p: Painter, world: World, tree: Tree, idx: int, assets: PlaceAssets, ctx: SeasonCtx, place: int
) -> None:
    st = world.tree_styles[tree.style]
    sty = ctx.style
    h = tree.height
    trunk_h = 0.38 * h
    tw = max(0.05 * h, 1.5)
    bark = np.asarray(st.trunk_rgb, np.float32)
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
    rx, ry = st.crown_w * h, st.crown_h * h
    cx, cy = tree.x, tree.y - trunk_h - ry * 0.85
    x0, x1 = max(int(cx - rx * 1.3), 0), min(int(cx + rx * 1.3) + 1, p.w)
    y0, y1 = max(int(cy - ry * 1.3), 0), min(int(cy + ry * 1.3) + 1, p.h)
    if x1 <= x0 or y1 <= y0:
        return
    key = idx
    if key not in assets.crowns:
        rng = rng_for(world.cfg.seed, place, NO_SESSION, Purpose.PLACE_TEXTURE, 100 + idx)
        assets.crowns[key] = fbm(rng, y1 - y0, x1 - x0, max(rx / 2.5, 2.0), octaves=4)
    n = assets.crowns[key]
    yy = (np.arange(y0, y1, dtype=np.float32)[:, None] + 0.5 - cy) / ry
    xx = (np.arange(x0, x1, dtype=np.float32)[None, :] + 0.5 - cx) / rx
    grain = assets.grain[y0:y1, x0:x1]
    region = p.img[y0:y1, x0:x1]
    lab = p.lab[y0:y1, x0:x1]
    srng = rng_for(*ctx.rng_seed, Purpose.SESSION_TEXTURE, 200 + idx)
    if st.kind == "conifer":
        # Tiers of needles, evergreen; snow rests on the upper side of each tier in winter.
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
        region[m] = col[m]
        lab[m] = 255
        return
    for x_a, y_a, x_b, y_b, t in tree.branches:
        p.line(np.array([[x_a, y_a], [x_b, y_b]]), max(t, 1.0), bark * 0.85)
        if sty.branch_snow > 0.1 and t >= 1.5:
            p.line(
                np.array([[x_a, y_a - 0.45 * t], [x_b, y_b - 0.45 * t]]),
                max(t * 0.45, 1.0),
                (0.9, 0.91, 0.93),
            )
    d = sty.foliage_density
    if d < 0.02:
        return
    r2 = xx**2 + yy**2
    f = (1.0 - r2) + 1.1 * (n - 0.5)
    t = 0.95 - 1.05 * d
    m = f > t
    mix = _smooth((fbm(srng, y1 - y0, x1 - x0, max(rx / 2.0, 2.0), octaves=2) - 0.35) * 3.0)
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
    region[m] = col[m]
    lab[m] = 255


def draw_hedge(
    p: Painter, world: World, hedge: Hedge, idx: int, assets: PlaceAssets, ctx: SeasonCtx, place: int
):
    st = ctx.style
    x0, x1 = max(int(np.floor(hedge.x0)), 0), min(int(np.ceil(hedge.x1)), p.w)
    y1 = min(int(np.ceil(hedge.y)), p.h)
    y0 = max(int(np.floor(hedge.y - 1.4 * hedge.height)), 0)
    if x1 <= x0 or y1 <= y0:
        return
    key = 1000 + idx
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


def draw_prop(p: Painter, world: World, prop: Prop, ctx: SeasonCtx) -> None:
    u, s = world.u, prop.scale
    x, y = prop.x, prop.y
    c = np.asarray(prop.color, np.float32)
    snow = ctx.style.branch_snow > 0.2
    if prop.kind == "lamp":
        hgt = 0.5 * u * s
        w = max(0.012 * u * s, 1.0)
        p.rect(x - w / 2, y - hgt, x + w / 2, y, c, vgrad=(1.1, 0.8))
        arm = 0.06 * u * s * (1 if prop.variant % 2 else -1)
        p.line(np.array([[x, y - hgt], [x + arm, y - hgt - 0.01 * u * s]]), max(w * 0.6, 1.0), c)
        p.ellipse(x + arm, y - hgt - 0.005 * u * s, max(0.018 * u * s, 1.0), max(0.008 * u * s, 1.0), c * 0.8)
    elif prop.kind == "sign":
        hgt = 0.3 * u * s
        w = max(0.008 * u * s, 1.0)
        p.rect(x - w / 2, y - hgt, x + w / 2, y, (0.55, 0.56, 0.58))
        r = max(0.028 * u * s, 1.5)
        plate = [(0.75, 0.12, 0.1), (0.1, 0.3, 0.65), (0.9, 0.9, 0.88), (0.1, 0.45, 0.25)][prop.variant]
        if prop.variant in (0, 1):
            p.ellipse(x, y - hgt, r, r, plate)
        else:
            p.rect(x - r, y - hgt - r * 0.8, x + r, y - hgt + r * 0.8, plate)
    elif prop.kind == "bench":
        bw, bh = 0.16 * u * s, 0.07 * u * s
        wood = np.array([0.45, 0.3, 0.18], np.float32) if prop.variant % 2 else c
        for lx in (x - bw * 0.4, x + bw * 0.4):
            p.rect(lx - bw * 0.03, y - bh * 0.55, lx + bw * 0.03, y, c * 0.7)
        p.rect(x - bw / 2, y - bh * 0.62, x + bw / 2, y - bh * 0.5, wood)
        p.rect(x - bw / 2, y - bh, x + bw / 2, y - bh * 0.72, wood * 0.9)
        if snow:
            p.rect(x - bw / 2, y - bh * 0.7, x + bw / 2, y - bh * 0.6, (0.92, 0.93, 0.95))
    elif prop.kind == "bin":
        bw, bh = 0.05 * u * s, 0.09 * u * s
        p.rect(x - bw / 2, y - bh, x + bw / 2, y, c, vgrad=(1.1, 0.75))
        p.rect(x - bw * 0.58, y - bh * 1.08, x + bw * 0.58, y - bh * 0.94, c * 0.8)
        if snow:
            p.rect(x - bw * 0.58, y - bh * 1.16, x + bw * 0.58, y - bh * 1.06, (0.92, 0.93, 0.95))
    elif prop.kind == "bollards":
        for k in range(3 + prop.variant % 3):
            bx = x + (k - 1.5) * 0.05 * u * s
            w, hgt = max(0.012 * u * s, 1.0), 0.06 * u * s
            p.rect(bx - w / 2, y - hgt, bx + w / 2, y, c * 1.2, vgrad=(1.2, 0.8))
    elif prop.kind == "hydrant":
        w, hgt = 0.022 * u * s, 0.05 * u * s
        col = (0.75, 0.15, 0.1) if prop.variant % 2 else (0.85, 0.7, 0.15)
        p.rect(x - w / 2, y - hgt, x + w / 2, y, col, vgrad=(1.15, 0.8))
        p.ellipse(x, y - hgt, w * 0.55, w * 0.4, col)
    elif prop.kind == "rack":
        for k in range(3):
            bx = x + (k - 1) * 0.045 * u * s
            r = 0.025 * u * s
            pts = np.array(
                [[bx - r, y], [bx - r, y - r * 1.4], [bx, y - r * 2.0], [bx + r, y - r * 1.4], [bx + r, y]]
            )
            p.line(pts, max(0.004 * u * s, 1.0), (0.6, 0.6, 0.62))


def draw_fence(p: Painter, world: World, fence: Fence) -> None:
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
