"""Per-place street layouts: what stands where, drawn from ``(seed, place)`` alone.

A place is a frontal street view in the canonical canvas: sky, a distant tree line, façades with
window grids and doors, a lawn, a paved sidewalk, a curb, a road and an optional grass verge, plus
trees, hedges, street furniture, fences and the slots that may hold a changing object. Sizes are in
units of the canvas height ``u``; things standing on the ground scale with their depth (row). The
layout is the same in every session; only appearance depends on the session.

All samplers below draw from the place's one layout stream in a fixed order: changing the order or
the number of draws changes the generated benchmark (and so needs a ``GENERATOR_VERSION`` bump).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lcdicd_zoo.data.synthetic.config import RGB
from lcdicd_zoo.data.synthetic.noise import NO_SESSION, Purpose, rng_for
from lcdicd_zoo.data.synthetic.objects import slot_footprint
from lcdicd_zoo.data.synthetic.styles import TreeStyle, jitter, pick
from lcdicd_zoo.data.synthetic.world import World

HORIZON_ABOVE_BASE = 0.12  # the horizon lies this far (in u) above the façades' base line
REFERENCE_ROW = 0.8  # the row (in u) where ground objects have their nominal size
_SLOT_ATTEMPTS = 12  # tries to place one slot before it is left out

Segment = tuple[float, float, float, float, float]  # x0, y0, x1, y1, thickness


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
    branches: tuple[Segment, ...]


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
class _Street:
    """The street's rows (horizon, ground bands, lane), vanishing column and lawn: what later samplers use."""

    u: float
    y_base: float
    y_hor: float
    lawn: bool
    y_lawn_end: float
    y_curb: float
    y_curb_end: float
    y_verge: float  # below the canvas (u + 1) when there is no verge
    y_lane: float
    vx: float

    def scale(self, y: float) -> float:
        """Depth scale at row ``y``, as :func:`depth_scale`."""
        return float((y - self.y_hor) / (REFERENCE_ROW * self.u - self.y_hor))


def sample_layout(world: World, place: int) -> PlaceLayout:
    """The structure of a place (identical in every session)."""
    cfg = world.cfg
    rng = rng_for(cfg.seed, place, NO_SESSION, Purpose.LAYOUT)
    street = _sample_street(rng, world)
    buildings = _sample_buildings(rng, world, street)
    trees = _sample_trees(rng, world, street)
    hedges = _sample_hedges(rng, world, street)
    props = _sample_props(rng, world, street)
    fences = _sample_fences(rng, world, street)
    slots = _sample_slots(rng, world, street, buildings)
    lamp = jitter(rng, (0.25, 0.27, 0.26), 0.2)
    return PlaceLayout(
        place=place,
        y_base=street.y_base,
        y_hor=street.y_hor,
        y_lawn_end=street.y_lawn_end,
        y_curb=street.y_curb,
        y_curb_end=street.y_curb_end,
        y_verge=street.y_verge,
        y_lane=street.y_lane,
        vx=street.vx,
        buildings=buildings,
        trees=trees,
        hedges=hedges,
        props=props,
        fences=fences,
        slots=slots,
        lamp_color=lamp,
        paving=float(rng.uniform(0.8, 1.3)),
        lane_yellow=bool(rng.random() < 0.4),
    )


def _sample_street(rng: np.random.Generator, world: World) -> _Street:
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
    return _Street(u, y_base, y_hor, lawn, y_lawn_end, y_curb, y_curb_end, y_verge, y_lane, vx)


def _sample_buildings(rng: np.random.Generator, world: World, street: _Street) -> tuple[Building, ...]:
    """A run of façades across the canvas with the odd gap (sky and distant trees show through)."""
    u, wc, y_base = world.u, world.wc, street.y_base
    buildings: list[Building] = []
    x = -u * float(rng.uniform(0.0, 0.3))
    while x < wc:
        if buildings and rng.random() < 0.2:
            x += u * float(rng.uniform(0.05, 0.25))
            continue
        bw = u * float(rng.uniform(0.3, 0.9))
        height = u * float(rng.uniform(0.2, 0.46))
        style = int(rng.integers(world.cfg.n_building_styles))
        doors = _sample_doors(rng, u, x, bw)
        sign = bool(rng.random() < 0.35)
        buildings.append(
            Building(x, x + bw, y_base - height, style, doors, sign, float(rng.uniform(0.92, 1.08)))
        )
        x += bw + u * float(rng.uniform(0.0, 0.03))
    return tuple(buildings)


def _sample_doors(rng: np.random.Generator, u: float, x: float, bw: float) -> tuple[tuple[float, float], ...]:
    doors = []
    for _ in range(int(rng.integers(0, 3))):
        dw = u * float(rng.uniform(0.04, 0.07))
        dx = x + float(rng.uniform(0.1, 0.9)) * bw
        doors.append((dx - dw / 2, dx + dw / 2))
    return tuple(doors)


def _sample_trees(rng: np.random.Generator, world: World, street: _Street) -> tuple[Tree, ...]:
    """Trees standing on the lawn / the back of the sidewalk."""
    u, wc = world.u, world.wc
    trees: list[Tree] = []
    for _ in range(int(rng.integers(1, 5))):
        tx = float(rng.uniform(0, wc))
        ty = street.y_base + u * float(rng.uniform(0.008, 0.035))
        th = u * float(rng.uniform(0.65, 1.05)) * street.scale(ty)
        st = int(rng.integers(world.cfg.n_tree_styles))
        trees.append(Tree(tx, ty, th, st, _branches(rng, tx, ty, th, world.tree_styles[st])))
    return tuple(trees)


def _sample_hedges(rng: np.random.Generator, world: World, street: _Street) -> tuple[Hedge, ...]:
    u, wc = world.u, world.wc
    hedges: list[Hedge] = []
    for _ in range(int(rng.integers(0, 3))):
        hx0 = float(rng.uniform(-0.1, 0.9)) * wc
        hy = street.y_base + u * float(rng.uniform(0.004, 0.012))
        hedges.append(
            Hedge(
                hx0,
                hx0 + u * float(rng.uniform(0.15, 0.6)),
                hy,
                u * float(rng.uniform(0.03, 0.05)),
                bool(rng.random() < 0.35),
            )
        )
    return tuple(hedges)


def _sample_props(rng: np.random.Generator, world: World, street: _Street) -> tuple[Prop, ...]:
    u = world.u
    props: list[Prop] = []
    vis0, vis1 = world.visible_x
    for _ in range(int(rng.integers(0, world.cfg.objects.static_clutter_max + 1))):
        kind = str(pick(rng, ["lamp", "lamp", "sign", "bench", "bin", "bollards", "hydrant", "rack"]))
        px = float(rng.uniform(vis0 - 0.1 * u, vis1 + 0.1 * u))
        if kind in ("lamp", "sign", "bollards", "hydrant"):  # these stand at the curb
            py = street.y_curb - u * float(rng.uniform(0.0, 0.012))
        else:
            py = float(rng.uniform(street.y_lawn_end + 0.02 * u, street.y_curb - 0.01 * u))
        color = jitter(
            rng, pick(rng, [(0.2, 0.22, 0.2), (0.15, 0.25, 0.2), (0.35, 0.3, 0.25), (0.45, 0.45, 0.47)]), 0.1
        )
        props.append(Prop(kind, px, py, street.scale(py), color, int(rng.integers(4))))
    return tuple(props)


def _sample_fences(rng: np.random.Generator, world: World, street: _Street) -> tuple[Fence, ...]:
    """At most one fence, at the front of the lawn (so only where there is one)."""
    wc = world.wc
    fences: list[Fence] = []
    if street.lawn and rng.random() < 0.5:
        f0 = float(rng.uniform(-0.2, 0.5)) * wc
        f1 = f0 + float(rng.uniform(0.3, 0.9)) * wc
        fy = street.y_lawn_end
        color = jitter(rng, pick(rng, [(0.12, 0.13, 0.12), (0.45, 0.35, 0.25), (0.6, 0.6, 0.6)]), 0.1)
        fences.append(Fence(f0, f1, fy, world.u * 0.07 * street.scale(fy), color))
    return tuple(fences)


def _sample_slots(
    rng: np.random.Generator, world: World, street: _Street, buildings: tuple[Building, ...]
) -> tuple[Slot, ...]:
    """Road, sidewalk and façade slots; same-kind slots never overlap.

    A slot's footprint is the widest object its kind may hold, so no session's contents overlap either.
    """
    u = world.u
    oc = world.cfg.objects
    vis0, vis1 = world.visible_x
    slots: list[Slot] = []
    spans: dict[str, list[tuple[float, float]]] = {"road": [], "sidewalk": [], "facade": []}
    counts = {
        "road": int(rng.integers(oc.road_slots_min, oc.road_slots_max + 1)),
        "sidewalk": int(rng.integers(oc.sidewalk_slots_min, oc.sidewalk_slots_max + 1)),
        "facade": int(rng.integers(oc.facade_slots_min, oc.facade_slots_max + 1)),
    }
    wide = [b for b in buildings if min(b.x1, vis1) - max(b.x0, vis0) > 0.2 * u]
    for kind in ("road", "sidewalk", "facade"):
        for _ in range(counts[kind]):
            for _attempt in range(_SLOT_ATTEMPTS):
                a, b, c = (float(v) for v in rng.random(3))
                if kind == "facade" and not wide:
                    break
                pos = _slot_position(world, street, wide, kind, a, b, c)
                if pos is None:
                    continue
                x, y, s = pos
                half = 0.5 * slot_footprint(kind, s, u, oc.size_scale)
                if all(x + half <= s0 or x - half >= s1 for s0, s1 in spans[kind]):
                    spans[kind].append((x - half, x + half))
                    slots.append(Slot(len(slots), kind, x, y, s))
                    break
    return tuple(slots)


def _slot_position(
    world: World, street: _Street, wide: list[Building], kind: str, a: float, b: float, c: float
) -> tuple[float, float, float] | None:
    """(x, y, depth scale) of a slot of ``kind`` from three uniform draws; None: this try is unusable."""
    u = world.u
    vis0, vis1 = world.visible_x
    if kind == "road":
        y = (
            street.y_curb_end
            + 0.05 * u
            + a * (min(0.91 * u, street.y_verge - 0.005 * u) - street.y_curb_end - 0.05 * u)
        )
        return vis0 + 0.06 * u + b * (vis1 - vis0 - 0.12 * u), y, street.scale(y)
    if kind == "sidewalk":
        y = street.y_lawn_end + 0.02 * u + a * (street.y_curb - 0.01 * u - street.y_lawn_end - 0.02 * u)
        return vis0 + 0.04 * u + b * (vis1 - vis0 - 0.08 * u), y, street.scale(y)
    # Façade: on a building wide enough to show, clear of the image edges and of its doors.
    bld = wide[int(c * len(wide)) % len(wide)]
    lo, hi = max(bld.x0, vis0) + 0.06 * u, min(bld.x1, vis1) - 0.06 * u
    if hi <= lo:
        return None
    x = lo + b * (hi - lo)
    if any(d0 - 0.05 * u < x < d1 + 0.05 * u for d0, d1 in bld.doors):
        return None
    return x, street.y_base - u * (0.05 + 0.03 * a), 1.0


def _branches(
    rng: np.random.Generator, x: float, y: float, height: float, st: TreeStyle
) -> tuple[Segment, ...]:
    """Recursive branch segments of a deciduous tree (drawn when the crown is sparse)."""
    if st.kind == "conifer":
        return ()
    trunk_h = 0.38 * height
    t0 = max(0.05 * height, 1.0)
    segs: list[Segment] = []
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
