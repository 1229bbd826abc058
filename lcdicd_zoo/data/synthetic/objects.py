"""Changing objects: categories, per-slot / per-session contents, and how each category is drawn.

Each object is a small articulated drawing (a car has body, cabin, windows, wheels and lights; a
pedestrian head, hair, torso, arms, legs and shoes; ...) whose size, shape variant and colours are
drawn from its own stream, so a slot's resident object looks the same in every session it appears in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lcdicd_zoo.data.synthetic.config import CATEGORIES, RGB, SyntheticConfig
from lcdicd_zoo.data.synthetic.noise import NO_SESSION, Purpose, rng_for, value_noise
from lcdicd_zoo.data.synthetic.painter import Painter

SLOT_CATEGORIES: dict[str, tuple[str, ...]] = {
    "road": ("car", "construction_machine"),
    "sidewalk": ("pedestrian", "table", "whiteboard"),
    "facade": ("poster",),
}
# Nominal height (in canvas-height units at depth scale 1) and width/height ratio ranges.
# Posters hang on the façade and are not depth-scaled.
SIZES: dict[str, tuple[float, float, float, float]] = {
    "car": (0.11, 0.145, 2.3, 2.8),
    "construction_machine": (0.19, 0.25, 1.3, 1.6),
    "pedestrian": (0.28, 0.34, 0.36, 0.44),
    "table": (0.12, 0.15, 1.5, 2.1),
    "whiteboard": (0.3, 0.36, 0.85, 1.1),
    "poster": (0.05, 0.085, 0.65, 1.35),
}
CATEGORY_IDS = {name: i + 1 for i, name in enumerate(CATEGORIES)}

_CAR_COLORS = [
    (0.88, 0.88, 0.87),
    (0.66, 0.67, 0.69),
    (0.1, 0.1, 0.11),
    (0.3, 0.31, 0.33),
    (0.58, 0.08, 0.07),
    (0.12, 0.22, 0.5),
    (0.12, 0.28, 0.2),
    (0.7, 0.62, 0.5),
    (0.45, 0.47, 0.5),
    (0.82, 0.82, 0.8),
]
_COATS = [
    (0.12, 0.14, 0.22),
    (0.1, 0.1, 0.1),
    (0.4, 0.4, 0.42),
    (0.38, 0.26, 0.18),
    (0.6, 0.14, 0.12),
    (0.18, 0.32, 0.22),
    (0.72, 0.65, 0.5),
    (0.2, 0.35, 0.6),
    (0.75, 0.55, 0.2),
]
_TROUSERS = [(0.15, 0.2, 0.35), (0.08, 0.08, 0.09), (0.35, 0.35, 0.37), (0.55, 0.5, 0.38), (0.25, 0.3, 0.45)]
_SKIN = [(0.85, 0.68, 0.56), (0.7, 0.52, 0.4), (0.5, 0.36, 0.26), (0.32, 0.22, 0.16), (0.9, 0.76, 0.66)]
_HAIR = [(0.1, 0.08, 0.06), (0.3, 0.2, 0.12), (0.6, 0.48, 0.3), (0.5, 0.5, 0.5), (0.2, 0.15, 0.1)]
_MACHINE = [(0.88, 0.66, 0.1), (0.86, 0.42, 0.08), (0.78, 0.2, 0.1), (0.85, 0.85, 0.82), (0.92, 0.74, 0.15)]
_TABLES = [(0.55, 0.38, 0.22), (0.85, 0.85, 0.83), (0.5, 0.5, 0.52), (0.42, 0.28, 0.16)]
_CLOTHS = [(0.7, 0.12, 0.12), (0.15, 0.3, 0.6), (0.9, 0.9, 0.88), (0.2, 0.5, 0.3), (0.8, 0.6, 0.1)]
_POSTERS = [
    (0.9, 0.88, 0.8),
    (0.85, 0.2, 0.15),
    (0.15, 0.3, 0.65),
    (0.95, 0.8, 0.2),
    (0.2, 0.55, 0.35),
    (0.6, 0.2, 0.55),
    (0.1, 0.1, 0.12),
    (0.95, 0.55, 0.15),
]
_MARKERS = [(0.1, 0.2, 0.6), (0.08, 0.08, 0.08), (0.7, 0.1, 0.1), (0.1, 0.45, 0.2)]


@dataclass(frozen=True)
class ObjectSpec:
    """One changing object. ``uid`` = (place, slot, variant); variant 0 is the slot's resident object."""

    uid: tuple[int, int, int]
    category: str
    h: float  # nominal height, canvas-height units at depth scale 1
    aspect: float  # width / height
    flip: bool
    color: RGB
    color2: RGB
    color3: RGB
    variant: int


def slot_footprint(kind: str, scale: float, u: float, size_scale: float) -> float:
    """Width in px of the widest object a slot of ``kind`` can hold (slots of one kind never overlap)."""
    return max(SIZES[c][1] * SIZES[c][3] for c in SLOT_CATEGORIES[kind]) * scale * u * size_scale * 1.15


def _choice(rng: np.random.Generator, options: list) -> RGB:
    c = np.clip(
        np.asarray(options[int(rng.integers(len(options)))]) * (1 + rng.uniform(-0.08, 0.08, 3)), 0, 1
    )
    return (float(c[0]), float(c[1]), float(c[2]))


def sample_object(
    cfg: SyntheticConfig, place: int, slot_index: int, slot_kind: str, variant: int
) -> ObjectSpec:
    rng = rng_for(cfg.seed, place, NO_SESSION, Purpose.OBJECT, slot_index, variant)
    cats = SLOT_CATEGORIES[slot_kind]
    wts = np.array([getattr(cfg.objects.category_weights, c) for c in cats], np.float64)
    cat = cats[
        int(np.searchsorted(np.cumsum(wts / wts.sum()), rng.random(), side="right").clip(0, len(cats) - 1))
    ]
    hmin, hmax, amin, amax = SIZES[cat]
    h = float(rng.uniform(hmin, hmax))
    aspect = float(rng.uniform(amin, amax))
    flip = bool(rng.random() < 0.5)
    var = int(rng.integers(0, 4))
    if cat == "car":
        c1, c2, c3 = _choice(rng, _CAR_COLORS), (0.12, 0.14, 0.17), (0.1, 0.1, 0.1)
    elif cat == "pedestrian":
        c1, c2, c3 = _choice(rng, _COATS), _choice(rng, _TROUSERS), _choice(rng, _SKIN)
    elif cat == "construction_machine":
        c1, c2, c3 = _choice(rng, _MACHINE), (0.18, 0.18, 0.19), (0.15, 0.17, 0.2)
    elif cat == "table":
        c1, c2, c3 = _choice(rng, _TABLES), _choice(rng, _CLOTHS), _choice(rng, _POSTERS)
    elif cat == "whiteboard":
        c1, c2, c3 = (
            (0.9, 0.91, 0.92),
            _choice(rng, [(0.7, 0.71, 0.73), (0.3, 0.3, 0.32)]),
            _choice(rng, _MARKERS),
        )
    else:
        c1, c2, c3 = _choice(rng, _POSTERS), _choice(rng, _POSTERS), _choice(rng, _POSTERS)
    return ObjectSpec((place, slot_index, variant), cat, h, aspect, flip, c1, c2, c3, var)


def slot_contents(cfg: SyntheticConfig, layout, session_code: int) -> dict[int, ObjectSpec]:
    """Which object each slot holds in a session (slots are filled independently per session)."""
    out: dict[int, ObjectSpec] = {}
    oc = cfg.objects
    for slot in layout.slots:
        u_fill, u_same = rng_for(cfg.seed, layout.place, session_code, Purpose.SLOTS, slot.index).random(2)
        if u_fill >= oc.fill_prob:
            continue
        variant = 0 if u_same < oc.same_object_prob else 1 + session_code
        out[slot.index] = sample_object(cfg, layout.place, slot.index, slot.kind, variant)
    return out


def object_size(spec: ObjectSpec, slot, u: float, size_scale: float) -> tuple[float, float]:
    h = spec.h * u * slot.scale * size_scale
    return h * spec.aspect, h


# ---------------------------------------------------------------------------------------- shadows


def object_shadows(spec: ObjectSpec, slot, u: float, size_scale: float, sun: float, length: float):
    """(contact-shadow ellipses, cast-shadow polygons) of an object standing on the ground."""
    if spec.category == "poster":
        return [], []
    w, h = object_size(spec, slot, u, size_scale)
    x, y = slot.x, slot.y
    low = {"car": 0.35, "construction_machine": 0.5, "table": 0.5, "whiteboard": 0.8, "pedestrian": 1.0}
    ao = [(x, y - 0.01 * h, 0.52 * w, max(0.05 * h, 1.0))]
    dx = sun * length * h * low[spec.category]
    dy = -0.12 * length * h
    inset = 0.12 * w if spec.category != "pedestrian" else 0.3 * w
    cast = [
        np.array(
            [
                [x - w / 2 + inset, y],
                [x + w / 2 - inset, y],
                [x + w / 2 - inset + dx, y + dy],
                [x - w / 2 + inset + dx, y + dy],
            ]
        )
    ]
    return ao, cast


# ---------------------------------------------------------------------------------------- drawing


class _Box:
    """Maps normalised object coordinates (0..1 across, 0..1 top to bottom) to canvas pixels."""

    def __init__(self, x0: float, y0: float, w: float, h: float, flip: bool) -> None:
        self.x0, self.y0, self.w, self.h, self.flip = x0, y0, w, h, flip

    def __call__(self, pts) -> np.ndarray:
        a = np.asarray(pts, np.float64).reshape(-1, 2).copy()
        if self.flip:
            a[:, 0] = 1.0 - a[:, 0]
        return np.stack([self.x0 + a[:, 0] * self.w, self.y0 + a[:, 1] * self.h], 1)

    def x(self, nx: float) -> float:
        return self.x0 + ((1.0 - nx) if self.flip else nx) * self.w

    def y(self, ny: float) -> float:
        return self.y0 + ny * self.h


@dataclass(frozen=True)
class DrawCtx:
    """Session facts the object drawings use."""

    session_code: int
    seed: int
    snow: float  # the session's branch_snow (snow on top of things)
    sky: RGB  # horizon colour, reflected by glass
    grain: np.ndarray  # the place's fine noise field (full canvas)
    stain: np.ndarray


def draw_object(
    p: Painter, spec: ObjectSpec, slot, u: float, size_scale: float, ctx: DrawCtx, label: int
) -> None:
    w, h = object_size(spec, slot, u, size_scale)
    if spec.category == "poster":
        x0, y0 = slot.x - w / 2, slot.y - h / 2
    else:
        x0, y0 = slot.x - w / 2, slot.y - h
    box = _Box(x0, y0, w, h, spec.flip)
    rng = rng_for(ctx.seed, spec.uid[0], NO_SESSION, Purpose.OBJECT, spec.uid[1], spec.uid[2], 1)
    snow_rng = rng_for(ctx.seed, spec.uid[0], ctx.session_code, Purpose.OBJECT, spec.uid[1], spec.uid[2], 2)
    snowy = ctx.snow > 0.2 and snow_rng.random() < 0.75
    _DRAW[spec.category](p, box, spec, rng, ctx, label, snowy)


def _nrect(
    p: Painter, b: _Box, a: tuple[float, float], c: tuple[float, float], color, lab: int, **kw
) -> None:
    """An axis-aligned rectangle given by two normalised corners (works for flipped objects)."""
    pts = b([a, c])
    p.rect(pts[:, 0].min(), pts[:, 1].min(), pts[:, 0].max(), pts[:, 1].max(), color, lab, **kw)


def _glass(ctx: DrawCtx, base=(0.12, 0.14, 0.17)) -> np.ndarray:
    return np.asarray(base, np.float32) * 0.6 + np.asarray(ctx.sky, np.float32) * 0.35


_SNOW = (0.92, 0.93, 0.95)


def _car(p: Painter, b: _Box, s: ObjectSpec, rng, ctx: DrawCtx, lab: int, snowy: bool) -> None:
    c = np.asarray(s.color, np.float32)
    kind = s.variant  # 0 sedan, 1 hatchback, 2 SUV, 3 van
    r = 0.2 if kind < 2 else 0.19
    wheel_x = (0.18, 0.8) if kind != 3 else (0.15, 0.84)
    belt = {0: 0.45, 1: 0.45, 2: 0.42, 3: 0.4}[kind]
    roof = {0: 0.05, 1: 0.03, 2: 0.0, 3: 0.0}[kind]
    if kind == 0:
        cabin = [(0.23, belt), (0.35, roof), (0.62, roof), (0.77, belt)]
    elif kind == 1:
        cabin = [(0.05, belt), (0.1, roof + 0.02), (0.6, roof), (0.76, belt)]
    elif kind == 2:
        cabin = [(0.04, belt), (0.07, roof), (0.66, roof), (0.8, belt)]
    else:
        cabin = [(0.02, belt), (0.03, roof), (0.8, roof), (0.95, belt)]
    rear_top = 0.43 if kind == 0 else belt
    body = [(0.0, 0.55), (0.02, rear_top), (0.2, belt - 0.03), (0.8, belt - 0.02), (0.97, belt + 0.05),
            (1.0, 0.6), (0.99, 0.82), (0.9, 0.86), (0.1, 0.86), (0.01, 0.82)]  # fmt: skip
    # Wheel arches (dark), body, cabin with pillars, windows.
    for wx in wheel_x:
        p.ellipse(b.x(wx), b.y(1.0 - r), r * 1.12 * b.h, r * 1.12 * b.h, (0.05, 0.05, 0.05), lab)
    p.poly(b(body), c, lab, tex=ctx.stain, tex_amp=0.06, vgrad=(1.18, 0.72))
    p.poly(b(cabin), c, lab, vgrad=(1.2, 1.0))
    inset = 0.035
    cx = sum(pt[0] for pt in cabin) / 4
    win = [(pt[0] + (inset if pt[0] < cx else -inset), min(pt[1] + inset * 1.5, belt - 0.02)) for pt in cabin]
    p.poly(b(win), _glass(ctx), lab, vgrad=(1.5, 0.7))
    # B-pillar (and C-pillar for long cabins).
    mid = 0.5 * (win[1][0] + win[2][0])
    for px_ in [mid] + ([0.5 * (mid + win[2][0])] if kind == 3 else []):
        p.line(b([(px_, roof), (px_, belt)]), max(0.035 * b.w * 0.4, 1.0), c * 0.9, lab)
    # Shoulder highlight, door seams, handle, lights, bumper.
    p.line(
        b([(0.03, belt + 0.04), (0.96, belt + 0.07)]),
        max(0.012 * b.h, 1.0),
        np.minimum(c * 1.25 + 0.08, 1),
        lab,
    )
    for dx in (0.36, mid + 0.01):
        p.line(b([(dx, belt + 0.02), (dx, 0.8)]), max(0.006 * b.h, 1.0), c * 0.55, lab)
    _nrect(p, b, (mid + 0.04, belt + 0.1), (mid + 0.09, belt + 0.13), c * 0.6, lab)
    _nrect(p, b, (0.955, 0.5), (0.995, 0.58), (0.95, 0.93, 0.8), lab)
    _nrect(p, b, (0.005, 0.5), (0.03, 0.6), (0.75, 0.08, 0.05), lab)
    _nrect(p, b, (0.0, 0.74), (1.0, 0.82), c * 0.5, lab, alpha=0.6)
    # Wheels: tyre, rim, hub.
    for wx in wheel_x:
        cxp, cyp, rr = b.x(wx), b.y(1.0 - r), r * b.h
        p.ellipse(cxp, cyp, rr, rr, (0.07, 0.07, 0.07), lab)
        p.ellipse(cxp, cyp, rr * 0.58, rr * 0.58, (0.62, 0.63, 0.65), lab, vgrad=(1.2, 0.8))
        p.ellipse(cxp, cyp, rr * 0.2, rr * 0.2, (0.35, 0.35, 0.37), lab)
    if snowy:
        top = [(pt[0], pt[1]) for pt in cabin[1:3]]
        band = [(top[0][0] - 0.02, top[0][1] + 0.01), (top[0][0], top[0][1] - 0.05),
                (top[1][0], top[1][1] - 0.05), (top[1][0] + 0.02, top[1][1] + 0.01)]  # fmt: skip
        p.poly(b(band), _SNOW, lab)
        p.poly(
            b([(0.78, belt - 0.02), (0.97, belt + 0.04), (0.97, belt + 0.0), (0.8, belt - 0.05)]), _SNOW, lab
        )


def _pedestrian(p: Painter, b: _Box, s: ObjectSpec, rng, ctx: DrawCtx, lab: int, snowy: bool) -> None:
    coat, trousers, skin = (np.asarray(v, np.float32) for v in (s.color, s.color2, s.color3))
    hair = np.asarray(_HAIR[s.variant % len(_HAIR)], np.float32)
    stride = float(rng.uniform(0.0, 0.22))
    swing = float(rng.uniform(-0.12, 0.12))
    winter = ctx.snow > 0.2
    coat_len = 0.62 if winter or s.variant == 3 else 0.5
    # Normalised x spans the box width (about 0.4 h): a head is ~0.25 w wide, shoulders ~0.5 w.
    for sgn in (-1.0, 1.0):
        hip = 0.5 + sgn * 0.075
        foot = 0.5 + sgn * (0.08 + stride * 0.5)
        leg = [(hip - 0.075, 0.5), (hip + 0.075, 0.5), (foot + 0.06, 0.955), (foot - 0.06, 0.955)]
        p.poly(b(leg), trousers * (1.0 if sgn > 0 else 0.85), lab, vgrad=(1.05, 0.8))
        p.ellipse(b.x(foot + sgn * 0.02), b.y(0.972), 0.09 * b.w, 0.022 * b.h, (0.08, 0.07, 0.07), lab)
    flare = 0.04 if winter else 0.0
    torso = [(0.3, 0.155), (0.7, 0.155), (0.75, 0.19), (0.68, 0.46), (0.68 + flare, coat_len),
             (0.32 - flare, coat_len), (0.32, 0.46), (0.25, 0.19)]  # fmt: skip
    p.poly(b(torso), coat, lab, tex=ctx.stain, tex_amp=0.08, vgrad=(1.15, 0.85))
    if not winter:  # an open jacket shows the shirt
        p.poly(b([(0.45, 0.16), (0.55, 0.16), (0.53, 0.45), (0.47, 0.45)]), trousers * 0.4 + 0.45, lab)
    arm_t = max(0.11 * b.w, 1.0)
    for sgn in (-1.0, 1.0):
        sx = 0.5 + sgn * 0.23
        hx = 0.5 + sgn * (0.27 + 0.05 * abs(swing)) + swing * 0.3
        p.line(b([(sx, 0.19), (0.5 + sgn * 0.27, 0.33), (hx, 0.5)]), arm_t, coat * 0.82, lab)
        p.ellipse(b.x(hx), b.y(0.515), 0.055 * b.w, 0.02 * b.h, skin, lab)
    if s.variant == 1:  # a shoulder bag
        _nrect(p, b, (0.66, 0.4), (0.82, 0.52), trousers * 0.7 + 0.1, lab)
    elif s.variant == 2:  # a backpack strap
        p.line(b([(0.36, 0.17), (0.4, 0.42)]), max(0.05 * b.w, 1.0), coat * 0.5, lab)
    # Neck, head, hair / hat.
    _nrect(p, b, (0.45, 0.12), (0.55, 0.165), skin * 0.9, lab)
    hx, hy = b.x(0.5), b.y(0.075)
    p.ellipse(hx, hy, 0.125 * b.w, 0.062 * b.h, skin, lab, vgrad=(1.1, 0.9))
    if winter:
        p.ellipse(hx, hy - 0.03 * b.h, 0.135 * b.w, 0.04 * b.h, coat * 0.6 + np.float32(0.15), lab)
        if snowy:
            p.ellipse(hx, hy - 0.062 * b.h, 0.09 * b.w, 0.01 * b.h, _SNOW, lab)
    else:
        p.ellipse(hx, hy - 0.028 * b.h, 0.13 * b.w, 0.04 * b.h, hair, lab)


def _machine(p: Painter, b: _Box, s: ObjectSpec, rng, ctx: DrawCtx, lab: int, snowy: bool) -> None:
    c = np.asarray(s.color, np.float32)
    dark = np.asarray(s.color2, np.float32)
    if s.variant % 2 == 0:  # excavator
        p.poly(
            b([(0.02, 0.82), (0.64, 0.82), (0.67, 0.91), (0.62, 1.0), (0.04, 1.0), (0.0, 0.91)]), dark, lab
        )
        for k in range(5):
            p.ellipse(b.x(0.08 + k * 0.12), b.y(0.91), 0.035 * b.w, 0.05 * b.h, (0.35, 0.35, 0.36), lab)
        _nrect(p, b, (0.08, 0.74), (0.58, 0.82), dark * 1.3, lab)
        p.poly(
            b([(0.0, 0.52), (0.62, 0.52), (0.62, 0.76), (0.02, 0.76)]),
            c,
            lab,
            tex=ctx.stain,
            tex_amp=0.2,
            vgrad=(1.1, 0.8),
        )
        p.poly(b([(0.0, 0.55), (0.12, 0.55), (0.12, 0.75), (0.0, 0.72)]), c * 0.8, lab)
        p.poly(b([(0.34, 0.18), (0.56, 0.18), (0.6, 0.52), (0.34, 0.52)]), c, lab, vgrad=(1.15, 0.9))
        p.poly(
            b([(0.37, 0.22), (0.53, 0.22), (0.56, 0.45), (0.37, 0.45)]), _glass(ctx), lab, vgrad=(1.4, 0.7)
        )
        boom_t = max(0.07 * b.h, 1.0)
        p.line(b([(0.56, 0.58), (0.8, 0.06), (0.97, 0.55)]), boom_t, c * 0.95, lab)
        p.line(b([(0.58, 0.64), (0.74, 0.24)]), max(boom_t * 0.35, 1.0), (0.75, 0.75, 0.77), lab)
        p.poly(b([(0.9, 0.55), (1.0, 0.56), (0.99, 0.78), (0.86, 0.8), (0.9, 0.7)]), dark * 1.6, lab)
        _nrect(p, b, (0.44, 0.13), (0.48, 0.18), (0.95, 0.5, 0.1), lab)
        top = [(0.34, 0.18), (0.56, 0.18)]
    else:  # wheel loader
        p.poly(
            b([(0.12, 0.38), (0.72, 0.38), (0.76, 0.74), (0.1, 0.74)]),
            c,
            lab,
            tex=ctx.stain,
            tex_amp=0.2,
            vgrad=(1.1, 0.8),
        )
        p.poly(b([(0.28, 0.04), (0.52, 0.04), (0.55, 0.38), (0.26, 0.38)]), c, lab)
        p.poly(b([(0.31, 0.08), (0.5, 0.08), (0.52, 0.34), (0.3, 0.34)]), _glass(ctx), lab, vgrad=(1.4, 0.7))
        p.line(b([(0.7, 0.5), (0.88, 0.6)]), max(0.06 * b.h, 1.0), c * 0.9, lab)
        p.poly(b([(0.84, 0.5), (1.0, 0.58), (1.0, 0.9), (0.84, 0.86)]), dark * 1.5, lab)
        for wx in (0.25, 0.63):
            p.ellipse(b.x(wx), b.y(0.79), 0.15 * b.w * 1.0, 0.21 * b.h, (0.08, 0.08, 0.08), lab)
            p.ellipse(b.x(wx), b.y(0.79), 0.07 * b.w, 0.1 * b.h, c * 0.85, lab)
        top = [(0.28, 0.04), (0.52, 0.04)]
    if snowy:
        p.poly(
            b(
                [
                    (top[0][0], top[0][1]),
                    (top[1][0], top[1][1]),
                    (top[1][0], top[1][1] - 0.04),
                    (top[0][0], top[0][1] - 0.04),
                ]
            ),
            _SNOW,
            lab,
        )


def _table(p: Painter, b: _Box, s: ObjectSpec, rng, ctx: DrawCtx, lab: int, snowy: bool) -> None:
    c = np.asarray(s.color, np.float32)
    leg_t = max(0.035 * b.w, 1.0)
    for lx, y_top, y_bot, shade in (
        (0.14, 0.12, 0.9, 0.6),
        (0.86, 0.12, 0.9, 0.6),
        (0.06, 0.2, 1.0, 0.85),
        (0.94, 0.2, 1.0, 0.85),
    ):
        p.line(b([(lx, y_top), (lx, y_bot)]), leg_t, c * shade if s.variant != 3 else (0.4, 0.4, 0.42), lab)
    p.poly(
        b([(0.08, 0.0), (0.92, 0.0), (1.0, 0.14), (0.0, 0.14)]),
        c,
        lab,
        tex=ctx.grain,
        tex_amp=0.08,
        vgrad=(0.95, 1.1),
    )
    _nrect(p, b, (0.0, 0.14), (1.0, 0.21), c * 0.7, lab)
    if s.variant == 2:  # a tablecloth
        cloth = np.asarray(s.color2, np.float32)
        p.poly(b([(0.0, 0.13), (1.0, 0.13), (1.02, 0.58), (-0.02, 0.58)]), cloth, lab, vgrad=(1.05, 0.8))
        p.line(b([(-0.01, 0.52), (1.01, 0.52)]), max(0.03 * b.h, 1.0), cloth * 0.6 + 0.3, lab)
    # A few items on top.
    for _ in range(int(rng.integers(0, 4))):
        ix = float(rng.uniform(0.12, 0.82))
        iw = float(rng.uniform(0.05, 0.14))
        ih = float(rng.uniform(0.08, 0.3))
        col = _choice(rng, _POSTERS)
        _nrect(p, b, (ix, 0.07 - ih), (ix + iw, 0.07), col, lab, vgrad=(1.1, 0.85))
    if snowy:
        p.poly(b([(0.08, -0.03), (0.92, -0.03), (1.0, 0.1), (0.0, 0.1)]), _SNOW, lab)


def _whiteboard(p: Painter, b: _Box, s: ObjectSpec, rng, ctx: DrawCtx, lab: int, snowy: bool) -> None:
    frame = np.asarray(s.color2, np.float32)
    t = max(0.035 * b.w, 1.0)
    for lx in (0.05, 0.95):
        p.line(b([(lx, 0.02), (lx, 0.93)]), t, frame, lab)
        p.line(b([(lx - 0.09, 0.94), (lx + 0.09, 0.94)]), t, frame * 0.8, lab)
        for wx in (lx - 0.08, lx + 0.08):
            p.ellipse(b.x(wx), b.y(0.97), 0.03 * b.w, 0.03 * b.h, (0.08, 0.08, 0.08), lab)
    p.line(b([(0.05, 0.8), (0.95, 0.8)]), max(t * 0.7, 1.0), frame * 0.9, lab)
    _nrect(p, b, (0.02, 0.03), (0.98, 0.67), frame, lab)
    board = b([(0.045, 0.05), (0.955, 0.645)])
    x0, x1 = min(board[:, 0]), max(board[:, 0])
    p.rect(x0, board[0, 1], x1, board[1, 1], s.color, lab, vgrad=(1.04, 0.93), tex=ctx.grain, tex_amp=0.02)
    # Marker writing and the odd sticky note.
    for _ in range(int(rng.integers(3, 9))):
        n = int(rng.integers(2, 6))
        sx, sy = float(rng.uniform(0.1, 0.8)), float(rng.uniform(0.1, 0.58))
        pts = [(sx, sy)]
        for _k in range(n):
            pts.append((float(np.clip(pts[-1][0] + rng.uniform(-0.05, 0.16), 0.08, 0.92)),
                        float(np.clip(pts[-1][1] + rng.uniform(-0.05, 0.05), 0.08, 0.62))))  # fmt: skip
        col = _MARKERS[int(rng.integers(len(_MARKERS)))] if rng.random() < 0.4 else s.color3
        p.line(b(pts), max(0.01 * b.h, 1.0), col, lab)
    for _ in range(int(rng.integers(0, 3))):
        nx, ny = float(rng.uniform(0.1, 0.82)), float(rng.uniform(0.1, 0.52))
        _nrect(p, b, (nx, ny), (nx + 0.08, ny + 0.07), (0.95, 0.88, 0.3), lab)
    p.rect(x0, board[1, 1], x1, board[1, 1] + max(0.02 * b.h, 1.0), frame * 0.85, lab)
    if snowy:
        p.rect(x0, board[0, 1] - max(0.02 * b.h, 1.0), x1, board[0, 1], _SNOW, lab)


def _poster(p: Painter, b: _Box, s: ObjectSpec, rng, ctx: DrawCtx, lab: int, snowy: bool) -> None:
    bg = np.asarray(s.color, np.float32)
    p.rect(b.x0, b.y0, b.x0 + b.w, b.y0 + b.h, bg, lab, tex=ctx.grain, tex_amp=0.04)
    ink = np.asarray((0.08, 0.08, 0.1) if bg.mean() > 0.5 else (0.95, 0.95, 0.92), np.float32)
    v = s.variant
    # A picture block: a two-colour noise image.
    if v in (0, 2, 3):
        py0, py1 = (0.08, 0.55) if v == 0 else ((0.05, 0.8) if v == 2 else (0.3, 0.75))
        px0, px1 = (0.08, 0.92) if v != 3 else (0.08, 0.5)
        pts = b([(px0, py0), (px1, py1)])
        x0, x1 = int(np.floor(min(pts[:, 0]))), int(np.ceil(max(pts[:, 0])))
        y0, y1 = int(np.floor(pts[0, 1])), int(np.ceil(pts[1, 1]))
        x0, x1, y0, y1 = max(x0, 0), min(x1, p.w), max(y0, 0), min(y1, p.h)
        if x1 > x0 and y1 > y0:
            n = value_noise(rng, y1 - y0, x1 - x0, max((x1 - x0) / 3.0, 1.5))[..., None]
            a, c2 = np.asarray(s.color2, np.float32), np.asarray(s.color3, np.float32)
            p.img[y0:y1, x0:x1] = a + (c2 - a) * np.clip((n - 0.3) * 2.0, 0, 1)
            p.lab[y0:y1, x0:x1] = lab
    # Text lines.
    if v == 1:
        rows = np.linspace(0.12, 0.88, 9)
    elif v == 0:
        rows = np.linspace(0.64, 0.9, 4)
    elif v == 2:
        rows = np.array([0.88])
    else:
        rows = np.linspace(0.1, 0.22, 2)
    th = max(0.025 * b.h, 0.6)
    for i, ry in enumerate(rows):
        lx1 = 0.9 - float(rng.uniform(0.0, 0.35)) * (i % 3 != 0)
        if v == 3 and ry > 0.25:
            continue
        pts = b([(0.1, ry), (lx1, ry)])
        p.rect(min(pts[:, 0]), pts[0, 1] - th, max(pts[:, 0]), pts[0, 1] + th, ink, lab)
    if v == 3:
        for ry in np.linspace(0.35, 0.72, 5):
            pts = b([(0.55, ry), (0.9, ry)])
            p.rect(min(pts[:, 0]), pts[0, 1] - th, max(pts[:, 0]), pts[0, 1] + th, ink, lab)
    if v == 0:  # header band
        _nrect(p, b, (0.0, 0.0), (1.0, 0.06), s.color3, lab)


_DRAW = {
    "car": _car,
    "pedestrian": _pedestrian,
    "construction_machine": _machine,
    "table": _table,
    "whiteboard": _whiteboard,
    "poster": _poster,
}
