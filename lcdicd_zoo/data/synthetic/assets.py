"""Per-place texture fields, drawn once from ``(seed, place)`` and reused for every session."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lcdicd_zoo.data.synthetic.layout import PlaceLayout
from lcdicd_zoo.data.synthetic.noise import NO_SESSION, Purpose, fbm, rng_for, standardise, value_noise
from lcdicd_zoo.data.synthetic.world import World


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
    # Crown / hedge noise, filled in lazily by the first session that draws them (keyed by element).
    crowns: dict[int, np.ndarray] = field(default_factory=dict)


def make_assets(world: World, layout: PlaceLayout) -> PlaceAssets:
    """The place's texture fields, in the order they are drawn from its texture stream."""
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
