"""Rendering one view: the canonical canvas of a (place, session), then the camera warp and photometry."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from lcdicd_zoo.data.synthetic.assets import PlaceAssets, make_assets
from lcdicd_zoo.data.synthetic.backdrop import apply_haze, draw_sky, draw_treeline
from lcdicd_zoo.data.synthetic.buildings import draw_building
from lcdicd_zoo.data.synthetic.camera import sample_homography, warp_image, warp_labels
from lcdicd_zoo.data.synthetic.config import SyntheticConfig
from lcdicd_zoo.data.synthetic.ground import draw_ground
from lcdicd_zoo.data.synthetic.layout import PlaceLayout, sample_layout
from lcdicd_zoo.data.synthetic.noise import Purpose, rng_for
from lcdicd_zoo.data.synthetic.objects import DrawCtx, ObjectSpec, draw_object, object_shadows, slot_contents
from lcdicd_zoo.data.synthetic.painter import Painter
from lcdicd_zoo.data.synthetic.seasons import (
    SESSION_CODE,
    SeasonCtx,
    photometric,
    resolve_season,
    sun_direction,
)
from lcdicd_zoo.data.synthetic.street_furniture import draw_fence, draw_prop
from lcdicd_zoo.data.synthetic.vegetation import draw_hedge, draw_tree
from lcdicd_zoo.data.synthetic.world import World, make_world

_SHIFT = 4


@dataclass
class Canvas:
    """The canonical-frame rendering of one place in one session."""

    img: np.ndarray  # (hc, wc, 3) float32
    labels: np.ndarray  # (hc, wc) uint8: slot index of the visible object, 255 elsewhere
    objects: dict[int, ObjectSpec]  # slot index -> the object it holds in this session


@dataclass
class RenderedView:
    """One output image with the visible mask of every object it holds, in output coordinates."""

    image: np.ndarray  # (h, w, 3) uint8 RGB
    object_masks: dict[int, np.ndarray]  # slot index -> (h, w) bool (may be all False: out of view)
    objects: dict[int, ObjectSpec]
    homography: np.ndarray  # canonical -> output, 3x3
    place: int
    session: str
    camera_session: str


def _shadow_pass(
    p: Painter, world: World, layout: PlaceLayout, ctx: SeasonCtx, objects: dict[int, ObjectSpec]
) -> None:
    """Cast shadows (sun, per season) and contact shadows on the ground, before anything stands on it."""
    st = ctx.style
    u = world.u
    cast = np.zeros((p.h, p.w), np.uint8)
    ao = np.zeros((p.h, p.w), np.uint8)
    sun, length = ctx.sun, st.shadow_length

    def poly(mask: np.ndarray, pts: np.ndarray, value: int) -> None:
        cv2.fillPoly(
            mask, [np.round(np.asarray(pts) * (1 << _SHIFT)).astype(np.int32)], value, cv2.LINE_8, _SHIFT
        )

    def ell(mask: np.ndarray, cx: float, cy: float, rx: float, ry: float, value: int) -> None:
        c = (int(round(cx * 16)), int(round(cy * 16)))
        ax = (max(int(round(rx * 16)), 1), max(int(round(ry * 16)), 1))
        cv2.ellipse(mask, c, ax, 0, 0, 360, value, -1, cv2.LINE_8, _SHIFT)

    for tree in layout.trees:
        ts = world.tree_styles[tree.style]
        dens = 1.0 if ts.kind == "conifer" else st.foliage_density
        h = tree.height
        rx = ts.crown_w * h
        ell(
            cast,
            tree.x + sun * length * h * 0.55,
            tree.y + 0.01 * u,
            rx * (1.0 + 0.4 * length),
            rx * 0.25,
            int(255 * (0.25 + 0.75 * dens)),
        )
        tw = max(0.05 * h, 1.5)
        poly(
            cast,
            np.array(
                [
                    [tree.x - tw / 2, tree.y],
                    [tree.x + tw / 2, tree.y],
                    [tree.x + tw / 2 + sun * length * h * 0.4, tree.y - 0.05 * length * h],
                    [tree.x - tw / 2 + sun * length * h * 0.4, tree.y - 0.05 * length * h],
                ]
            ),
            255,
        )
    for prop in layout.props:
        hgt = {"lamp": 0.5, "sign": 0.3}.get(prop.kind, 0.08) * u * prop.scale
        wd = max(0.012 * u * prop.scale, 1.0) if prop.kind in ("lamp", "sign") else 0.1 * u * prop.scale
        poly(
            cast,
            np.array(
                [
                    [prop.x - wd / 2, prop.y],
                    [prop.x + wd / 2, prop.y],
                    [prop.x + wd / 2 + sun * length * hgt, prop.y - 0.1 * length * hgt],
                    [prop.x - wd / 2 + sun * length * hgt, prop.y - 0.1 * length * hgt],
                ]
            ),
            255,
        )
    slots = {s.index: s for s in layout.slots}
    for idx, spec in objects.items():
        a, c = object_shadows(spec, slots[idx], u, world.cfg.objects.size_scale, sun, length)
        for cx, cy, rx, ry in a:
            ell(ao, cx, cy, rx, ry, 255)
        for pts in c:
            poly(cast, pts, 255)
    y0 = max(int(layout.y_base), 0)
    sig = max(0.004 * u, 0.6)
    c = cv2.GaussianBlur(cast[y0:], (0, 0), sig).astype(np.float32) / 255.0
    a = cv2.GaussianBlur(ao[y0:], (0, 0), sig * 1.5).astype(np.float32) / 255.0
    factor = np.clip(1.0 - st.shadow_strength * c - 0.45 * a, 0.2, 1.0)
    p.img[y0:] *= factor[..., None]


def render_canvas(world: World, layout: PlaceLayout, assets: PlaceAssets, session: str) -> Canvas:
    """Draw the place in the canonical frame with the session's appearance and slot contents."""
    cfg = world.cfg
    code = SESSION_CODE[session]
    st = resolve_season(cfg, session)
    ctx = SeasonCtx(session, st, sun_direction(cfg.seed, session), (cfg.seed, layout.place, code))
    rng = rng_for(cfg.seed, layout.place, code, Purpose.SESSION_TEXTURE)
    p = Painter(world.hc, world.wc)
    draw_sky(p, world, layout, st, rng)
    draw_treeline(p, world, layout, assets, st, rng)
    for b in layout.buildings:
        draw_building(p, world, layout, b, assets, ctx)
    objects = slot_contents(cfg, layout, code)
    dctx = DrawCtx(code, cfg.seed, st.branch_snow, st.sky_horizon_rgb, assets.grain, assets.stain)
    slots = {s.index: s for s in layout.slots}
    size_scale = cfg.objects.size_scale
    for idx, spec in objects.items():
        if slots[idx].kind == "facade":
            draw_object(p, spec, slots[idx], world.u, size_scale, dctx, idx)
    draw_ground(p, world, layout, assets, ctx, rng)
    _shadow_pass(p, world, layout, ctx, objects)
    # Painter's algorithm over everything standing on the ground: far (small row) first.
    standing: list[tuple[float, int, int]] = []
    standing += [(t.y, 0, i) for i, t in enumerate(layout.trees)]
    standing += [(hd.y, 1, i) for i, hd in enumerate(layout.hedges)]
    standing += [(f.y, 2, i) for i, f in enumerate(layout.fences)]
    standing += [(pr.y, 3, i) for i, pr in enumerate(layout.props)]
    standing += [(slots[i].y, 4, i) for i in objects if slots[i].kind != "facade"]
    for _, kind, i in sorted(standing):
        if kind == 0:
            draw_tree(p, world, layout.trees[i], i, assets, ctx, layout.place)
        elif kind == 1:
            draw_hedge(p, world, layout.hedges[i], i, assets, ctx, layout.place)
        elif kind == 2:
            draw_fence(p, world, layout.fences[i])
        elif kind == 3:
            draw_prop(p, world, layout.props[i], ctx)
        else:
            draw_object(p, objects[i], slots[i], world.u, size_scale, dctx, i)
    apply_haze(p, layout, st)
    return Canvas(p.img, p.lab, objects)


def view_homography(world: World, place: int, session: str) -> np.ndarray:
    """The camera of the (place, session) view: canonical canvas -> output image."""
    rng = rng_for(world.cfg.seed, place, SESSION_CODE[session], Purpose.CAMERA)
    return sample_homography(rng, world.cfg.camera, (world.wc, world.hc), (world.w, world.h))


def finish_view(world: World, canvas: Canvas, hom: np.ndarray, place: int, session: str) -> np.ndarray:
    """Warp the canvas into the output image and apply the session's photometry (uint8 RGB)."""
    img = warp_image(canvas.img, hom, (world.w, world.h))
    rng = rng_for(world.cfg.seed, place, SESSION_CODE[session], Purpose.PHOTOMETRIC)
    return photometric(img, resolve_season(world.cfg, session), rng)


def object_masks(labels_out: np.ndarray, objects: dict[int, ObjectSpec]) -> dict[int, np.ndarray]:
    return {idx: labels_out == idx for idx in sorted(objects)}


def render_view(
    cfg: SyntheticConfig, place: int, session: str, camera_session: str | None = None
) -> RenderedView:
    """Render the (place, session) image exactly as the generator writes it, with object masks.

    With ``camera_session`` the session's scene is seen through the camera of the
    ``(place, camera_session)`` view: this is where a reference's objects project into a query.
    """
    world = make_world(cfg)
    layout = sample_layout(world, place)
    assets = make_assets(world, layout)
    canvas = render_canvas(world, layout, assets, session)
    cam = camera_session or session
    hom = view_homography(world, place, cam)
    image = finish_view(world, canvas, hom, place, session)
    labels = warp_labels(canvas.labels, hom, (world.w, world.h))
    return RenderedView(
        image, object_masks(labels, canvas.objects), dict(canvas.objects), hom, place, session, cam
    )
