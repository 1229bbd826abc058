"""Season appearance: resolved per-session styles, the renderer's session context, and photometry.

The scene renderer reads the resolved :class:`SeasonStyle` (foliage, snow, sky, shadows), with the
sun side and the session's stream seed in a :class:`SeasonCtx`; after the camera warp,
:func:`photometric` applies exposure, contrast, white balance, saturation, vignetting, snowfall, blur
and sensor noise in output-image space, then quantises to uint8.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import cv2
import numpy as np

from lcdicd_zoo.data.synthetic.config import SESSIONS, SeasonStyle, SyntheticConfig

SESSION_CODE = {s: i for i, s in enumerate(SESSIONS)}
_UNIT_FIELDS = (
    "foliage_density",
    "branch_snow",
    "ground_snow",
    "pavement_snow",
    "fallen_leaves",
    "cloud_cover",
    "shadow_strength",
    "haze",
    "snowfall",
)
# Blur sigmas are given for a 320-px-wide image and scaled with the width, so presets of different
# resolution look equally sharp.
BLUR_REFERENCE_WIDTH = 320.0


@dataclasses.dataclass(frozen=True)
class SeasonCtx:
    """What the renderer needs to know about the session being drawn."""

    name: str
    style: SeasonStyle
    sun: float  # +1 / -1: side to which shadows fall
    rng_seed: tuple[int, ...]  # (seed, place, session code): base of per-element streams


def resolve_season(cfg: SyntheticConfig, session: str) -> SeasonStyle:
    """The session's style with ``season_strength`` applied (a blend towards the mean season)."""
    return _resolve(cfg.season_strength, tuple(_astuple(cfg.season(s)) for s in SESSIONS), session)


def _astuple(st: SeasonStyle) -> tuple:
    return tuple(getattr(st, f.name) for f in dataclasses.fields(SeasonStyle))


@lru_cache(maxsize=64)
def _resolve(strength: float, styles: tuple, session: str) -> SeasonStyle:
    names = [f.name for f in dataclasses.fields(SeasonStyle)]
    own = dict(zip(names, styles[SESSION_CODE[session]], strict=True))
    if strength == 1.0:
        return SeasonStyle(**own)
    out = {}
    for i, name in enumerate(names):
        vals = [np.asarray(st[i], np.float64) for st in styles]
        mean = np.mean(vals, axis=0)
        v = mean + strength * (np.asarray(own[name], np.float64) - mean)
        if name in _UNIT_FIELDS:
            v = np.clip(v, 0.0, 1.0)
        elif name in ("brightness", "contrast", "saturation"):
            v = np.clip(v, 0.05, 3.0)
        elif name in ("noise_sigma", "blur_sigma", "illumination_jitter", "shadow_length"):
            v = np.maximum(v, 0.0)
        elif v.ndim == 1:
            v = np.clip(v, 0.0, 1.0)
        out[name] = tuple(float(x) for x in v) if v.ndim == 1 else float(v)
    return SeasonStyle(**out)


def sun_direction(seed: int, session: str) -> float:
    """+1 or -1: the side to which shadows fall in a session (one sun position per recording day)."""
    return 1.0 if (seed * 7 + SESSION_CODE[session] * 3) % 2 == 0 else -1.0


@lru_cache(maxsize=16)
def _vignette(h: int, w: int) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    r2 = ((xx - w / 2) / (w / 2)) ** 2 + ((yy - h / 2) / (h / 2)) ** 2
    return (1.0 - 0.12 * r2).astype(np.float32)[..., None]


def photometric(img: np.ndarray, st: SeasonStyle, rng: np.random.Generator) -> np.ndarray:
    """Exposure, contrast, white balance, saturation, vignette, snowfall, blur, noise -> RGB uint8."""
    h, w = img.shape[:2]
    j = st.illumination_jitter
    e_gain, e_temp, e_con = rng.normal(0.0, 1.0, 3)
    gain = st.brightness * float(np.exp(j * e_gain))
    temp = st.color_temperature + j * 2.0 * e_temp
    contrast = st.contrast * float(np.exp(0.5 * j * e_con))
    lum = img @ np.array([0.299, 0.587, 0.114], np.float32)
    mean = float(lum.mean())
    img = mean + (img - mean) * contrast
    lum = mean + (lum - mean) * contrast
    img = lum[..., None] + (img - lum[..., None]) * st.saturation
    wb = np.array([1.0 + 0.13 * temp, 1.0 + 0.015 * temp, 1.0 - 0.16 * temp], np.float32)
    img = img * (gain * wb) * _vignette(h, w)

    if st.snowfall > 0:
        img = _snowfall(img, st.snowfall, rng)
    sigma = st.blur_sigma * w / BLUR_REFERENCE_WIDTH
    if sigma > 0.05:
        img = cv2.GaussianBlur(img, (0, 0), sigma)
    if st.noise_sigma > 0:
        # Sensor noise: per-channel shot-like noise plus a luminance component (chroma noise is weaker).
        n = rng.standard_normal((h, w, 3), dtype=np.float32) * 0.6
        n += rng.standard_normal((h, w, 1), dtype=np.float32) * 0.8
        img = img + n * (st.noise_sigma / 255.0)
    return np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8)


def _snowfall(img: np.ndarray, density: float, rng: np.random.Generator) -> np.ndarray:
    """Falling snowflakes: sparse bright dots, larger ones slightly blurred (out of focus)."""
    h, w = img.shape[:2]
    u = rng.random(2)
    flakes = np.zeros((h, w), np.float32)
    n = int(density * h * w * 0.004)
    if n > 0:
        idx = rng.integers(0, h * w, n)
        bright = rng.uniform(0.5, 1.0, n).astype(np.float32)
        flakes.reshape(-1)[idx] = bright
        r = max(1, int(round(w / 320.0)))
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
        big = cv2.dilate(flakes * (flakes > 0.8), k)
        flakes = np.maximum(flakes, big)
        # A small vertical streak: flakes move during exposure.
        flakes = cv2.GaussianBlur(flakes, (0, 0), sigmaX=0.5 * r, sigmaY=(0.8 + 0.6 * u[0]) * r)
        flakes = np.clip(flakes * 2.2, 0.0, 0.9)[..., None]
        img = img * (1.0 - flakes) + flakes * np.float32(0.95)
    # Falling snow also veils the scene a little.
    veil = 0.06 * density * (0.7 + 0.6 * u[1])
    return img * (1.0 - veil) + veil * np.float32(0.85)
