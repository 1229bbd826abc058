"""The world's shared building and tree styles, drawn once per seed.

Few styles are shared by all places, so that different places look alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from lcdicd_zoo.data.synthetic.config import RGB, SyntheticConfig
from lcdicd_zoo.data.synthetic.noise import NO_SESSION, Purpose, rng_for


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


def jitter(rng: np.random.Generator, rgb: RGB, amount: float) -> RGB:
    """``rgb`` with each channel scaled by an independent factor in ``1 ± amount`` (clipped to [0, 1])."""
    v = np.clip(np.asarray(rgb) * (1.0 + rng.uniform(-amount, amount, 3)), 0.0, 1.0)
    return (float(v[0]), float(v[1]), float(v[2]))


def pick(rng: np.random.Generator, options: list) -> object:
    """One of ``options``, uniformly."""
    return options[int(rng.integers(len(options)))]


def make_palette(cfg: SyntheticConfig) -> tuple[tuple[BuildingStyle, ...], tuple[TreeStyle, ...]]:
    """The world's shared building and tree styles (few, so that different places look alike)."""
    return _palette(cfg.seed, cfg.n_building_styles, cfg.n_tree_styles)


@lru_cache(maxsize=16)
def _palette(seed: int, nb: int, nt: int) -> tuple[tuple[BuildingStyle, ...], tuple[TreeStyle, ...]]:
    rng = rng_for(seed, 0, NO_SESSION, Purpose.PALETTE)
    bstyles = tuple(_building_style(rng, i) for i in range(nb))
    tstyles = tuple(_tree_style(rng, i) for i in range(nt))
    return bstyles, tstyles


def _building_style(rng: np.random.Generator, i: int) -> BuildingStyle:
    kinds = ["brick", "concrete", "glass", "stucco"]
    # The first four styles cover every kind; later ones repeat a kind at random.
    kind = kinds[i % 4] if i < 4 else str(pick(rng, kinds))
    glass = kind == "glass"
    return BuildingStyle(
        kind=kind,
        wall_rgb=jitter(rng, pick(rng, _WALLS[kind]), 0.08),
        trim_rgb=jitter(rng, pick(rng, [(0.85, 0.84, 0.8), (0.3, 0.3, 0.32), (0.6, 0.58, 0.55)]), 0.05),
        glass_rgb=jitter(rng, pick(rng, [(0.2, 0.27, 0.33), (0.16, 0.2, 0.24), (0.25, 0.32, 0.3)]), 0.1),
        door_rgb=jitter(rng, pick(rng, [(0.35, 0.22, 0.15), (0.2, 0.25, 0.3), (0.5, 0.15, 0.12)]), 0.1),
        floor_h=float(rng.uniform(0.065, 0.09)),
        ground_floor_h=float(rng.uniform(0.1, 0.13)),
        win_pitch=float(rng.uniform(0.05, 0.085)) if not glass else float(rng.uniform(0.04, 0.06)),
        win_w=float(rng.uniform(0.45, 0.7)) if not glass else 0.92,
        win_h=float(rng.uniform(0.45, 0.65)) if not glass else 0.9,
        brick_h=float(rng.uniform(0.0075, 0.011)),
        blinds=float(rng.uniform(0.05, 0.35)),
    )


def _tree_style(rng: np.random.Generator, i: int) -> TreeStyle:
    tkinds = ["round", "oval", "conifer", "round"]
    kind = tkinds[i % 4] if i < 4 else str(pick(rng, ["round", "oval", "conifer"]))
    cw, ch = {"round": (0.36, 0.32), "oval": (0.24, 0.4), "conifer": (0.22, 0.45)}[kind]
    return TreeStyle(
        kind=kind,
        trunk_rgb=jitter(rng, (0.3, 0.24, 0.2), 0.15),
        crown_w=cw * float(rng.uniform(0.85, 1.15)),
        crown_h=ch * float(rng.uniform(0.85, 1.15)),
        tint=jitter(rng, (1.0, 1.0, 1.0), 0.12),
        flowering=bool(kind != "conifer" and rng.random() < 0.4),
    )
