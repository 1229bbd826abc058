"""Per-view camera jitter: a homography from the canonical canvas into the output image."""

from __future__ import annotations

import cv2
import numpy as np

from lcdicd_zoo.data.synthetic.config import CameraConfig
from lcdicd_zoo.data.synthetic.painter import BACKGROUND


def sample_homography(
    rng: np.random.Generator, cam: CameraConfig, canvas_wh: tuple[int, int], out_wh: tuple[int, int]
) -> np.ndarray:
    """Canonical -> output homography (3x3 float64) with random shift, zoom, roll and perspective.

    The output corners are mapped to a jittered quadrilateral around the canvas centre. If that quad
    leaves the canvas, the same jitter is shrunk (deterministically) until it fits, so no view ever
    shows pixels from outside the rendered scene.
    """
    wc, hc = canvas_wh
    w, h = out_wh
    raw = rng.uniform(-1.0, 1.0, 12)  # always 12 draws: shift(2), zoom, roll, corners(8)
    out = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float64)
    base = out - np.array([w / 2, h / 2])
    quad = base + np.array([wc / 2, hc / 2])
    for k in (1.0, 0.75, 0.5, 0.25, 0.0):
        zoom = np.exp(k * raw[2] * np.log1p(cam.max_scale_change))
        theta = np.deg2rad(k * raw[3] * cam.max_rotation_deg)
        c, s = np.cos(theta), np.sin(theta)
        rot = np.array([[c, -s], [s, c]])
        shift = k * raw[0:2] * cam.max_shift_frac * np.array([w, h])
        persp = k * raw[4:12].reshape(4, 2) * cam.max_perspective_frac * w
        # The output shows a region of the canvas 1/zoom the output size (zoom > 1 = closer).
        quad = (base / zoom) @ rot.T + persp + np.array([wc / 2, hc / 2]) + shift
        if (
            quad[:, 0].min() >= 0
            and quad[:, 1].min() >= 0
            and quad[:, 0].max() <= wc
            and quad[:, 1].max() <= hc
        ):
            break
    return cv2.getPerspectiveTransform(quad.astype(np.float32), out.astype(np.float32)).astype(np.float64)


def warp_image(canvas: np.ndarray, hom: np.ndarray, out_wh: tuple[int, int]) -> np.ndarray:
    return cv2.warpPerspective(canvas, hom, out_wh, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)


def warp_labels(labels: np.ndarray, hom: np.ndarray, out_wh: tuple[int, int]) -> np.ndarray:
    """Nearest-neighbour warp of the label map (object masks in output coordinates)."""
    return cv2.warpPerspective(
        labels, hom, out_wh, flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=BACKGROUND
    )
