"""Seeded generators and vectorised value-noise textures (random low-res grids, cubic upsampling)."""

from __future__ import annotations

from enum import IntEnum
from statistics import NormalDist

import cv2
import numpy as np


class Purpose(IntEnum):
    """What a random stream is for; part of its seed so that streams never overlap."""

    PALETTE = 1
    LAYOUT = 2
    PLACE_TEXTURE = 3
    CAMERA = 4
    SLOTS = 5
    OBJECT = 6
    SESSION_TEXTURE = 7
    PHOTOMETRIC = 8


NO_SESSION = 9  # session code for streams that do not depend on the session


def rng_for(seed: int, *keys: int) -> np.random.Generator:
    """A generator that depends only on ``(seed, *keys)``, never on the order of generation."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), *(int(k) for k in keys)]))


def value_noise(
    rng: np.random.Generator, h: int, w: int, cell_y: float, cell_x: float | None = None
) -> np.ndarray:
    """Smooth noise of shape (h, w), roughly uniform in [0, 1], with feature size ``cell`` pixels."""
    cell_x = cell_y if cell_x is None else cell_x
    cell_y, cell_x = max(float(cell_y), 1.0), max(float(cell_x), 1.0)
    gh = int(np.ceil(h / cell_y)) + 3
    gw = int(np.ceil(w / cell_x)) + 3
    grid = rng.random((gh, gw), dtype=np.float32)
    uh, uw = max(int(round(gh * cell_y)), h + 1), max(int(round(gw * cell_x)), w + 1)
    up = cv2.resize(grid, (uw, uh), interpolation=cv2.INTER_CUBIC)
    # A random sub-window so that the lattice does not line up with the canvas origin.
    oy = int(rng.integers(0, uh - h + 1))
    ox = int(rng.integers(0, uw - w + 1))
    return up[oy : oy + h, ox : ox + w]


def fbm(
    rng: np.random.Generator,
    h: int,
    w: int,
    cell: float,
    octaves: int = 4,
    persistence: float = 0.5,
    aspect: float = 1.0,
) -> np.ndarray:
    """Multi-octave value noise, mean ~0.5, in about [0, 1]. ``aspect`` > 1 stretches features along x."""
    out = np.zeros((h, w), np.float32)
    amp, total = 1.0, 0.0
    for i in range(octaves):
        c = cell / (2.0**i)
        if c < 1.0:
            break
        out += amp * value_noise(rng, h, w, c, c * aspect)
        total += amp
        amp *= persistence
    return out / max(total, 1e-6)


def smooth_fbm(
    rng: np.random.Generator, h: int, w: int, cell: float, octaves: int = 4, aspect: float = 1.0
) -> np.ndarray:
    """:func:`fbm` computed at half resolution and upsampled: 4x cheaper, for fields without fine detail."""
    hh, hw = max((h + 1) // 2, 1), max((w + 1) // 2, 1)
    half = fbm(rng, hh, hw, cell / 2.0, octaves=octaves, aspect=aspect)
    return cv2.resize(half, (w, h), interpolation=cv2.INTER_LINEAR)


def standardise(n: np.ndarray) -> np.ndarray:
    """Zero mean, unit variance (so that thresholds map to coverage fractions)."""
    return (n - n.mean()) / (n.std() + 1e-6)


def coverage_threshold(frac: float) -> float:
    """Threshold ``t`` with P(z > t) = frac for a standard-normal z (frac clipped to (0, 1))."""
    frac = min(max(frac, 1e-4), 1 - 1e-4)
    return NormalDist().inv_cdf(1.0 - frac)


def coverage_mask(z: np.ndarray, frac: float, softness: float = 0.0) -> np.ndarray:
    """A [0, 1] mask covering about ``frac`` of a standardised field ``z`` (soft edge ``softness`` wide)."""
    if frac <= 0.0:
        return np.zeros(z.shape, np.float32)
    if frac >= 1.0:
        return np.ones(z.shape, np.float32)
    t = coverage_threshold(frac)
    if softness <= 0:
        return (z > t).astype(np.float32)
    return np.clip((z - t) / softness + 0.5, 0.0, 1.0).astype(np.float32)
