"""A float RGB canvas with a label map: every primitive paints colour and records who owns the pixel.

The label map is how object masks stay exact under occlusion: scene elements drawn later over an
object reset its pixels to ``BACKGROUND``, so ``labels == slot`` is the object's visible part.
Primitives work on the bounding window of the shape only (OpenCV rasterises into a small mask).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import cv2
import numpy as np

BACKGROUND = 255  # label of scene pixels (slots use 0..254)
_SHIFT = 4  # sub-pixel bits for OpenCV rasterisation
_ONE = 1 << _SHIFT

Color = Sequence[float] | np.ndarray
Region = tuple[slice, slice]


class Painter:
    """Canvas of shape (h, w, 3) float32 in [0, 1] plus a uint8 label map."""

    def __init__(self, h: int, w: int) -> None:
        self.h, self.w = h, w
        self.img = np.zeros((h, w, 3), np.float32)
        self.lab = np.full((h, w), BACKGROUND, np.uint8)

    # ------------------------------------------------------------------ masks

    def _window(self, x0: float, y0: float, x1: float, y1: float) -> tuple[int, int, int, int] | None:
        ix0, iy0 = max(int(np.floor(x0)) - 1, 0), max(int(np.floor(y0)) - 1, 0)
        ix1, iy1 = min(int(np.ceil(x1)) + 2, self.w), min(int(np.ceil(y1)) + 2, self.h)
        if ix1 <= ix0 or iy1 <= iy0:
            return None
        return ix0, iy0, ix1, iy1

    def mask_of(
        self, bbox: tuple[float, float, float, float], draw: Callable[[np.ndarray, np.ndarray], None]
    ) -> tuple[Region, np.ndarray] | None:
        """Rasterise ``draw(mask, offset)`` in the window around ``bbox``; offset is in fixed point."""
        win = self._window(*bbox)
        if win is None:
            return None
        x0, y0, x1, y1 = win
        m = np.zeros((y1 - y0, x1 - x0), np.uint8)
        draw(m, np.array([x0, y0], np.float64))
        if not m.any():
            return None
        return (slice(y0, y1), slice(x0, x1)), m.astype(bool)

    def poly_mask(self, pts: np.ndarray) -> tuple[Region, np.ndarray] | None:
        pts = np.asarray(pts, np.float64).reshape(-1, 2)
        lo, hi = pts.min(0), pts.max(0)

        def draw(m: np.ndarray, off: np.ndarray) -> None:
            p = np.round((pts - off) * _ONE).astype(np.int32)
            cv2.fillPoly(m, [p], 1, lineType=cv2.LINE_8, shift=_SHIFT)

        return self.mask_of((lo[0], lo[1], hi[0], hi[1]), draw)

    def ellipse_mask(self, cx: float, cy: float, rx: float, ry: float, angle: float = 0.0):
        r = max(rx, ry)

        def draw(m: np.ndarray, off: np.ndarray) -> None:
            c = (int(round((cx - off[0]) * _ONE)), int(round((cy - off[1]) * _ONE)))
            axes = (max(int(round(rx * _ONE)), 1), max(int(round(ry * _ONE)), 1))
            cv2.ellipse(m, c, axes, angle, 0, 360, 1, -1, cv2.LINE_8, _SHIFT)

        return self.mask_of((cx - r, cy - r, cx + r, cy + r), draw)

    def line_mask(self, pts: np.ndarray, thickness: float):
        pts = np.asarray(pts, np.float64).reshape(-1, 2)
        lo, hi = pts.min(0) - thickness, pts.max(0) + thickness
        t = max(int(round(thickness)), 1)

        def draw(m: np.ndarray, off: np.ndarray) -> None:
            p = np.round((pts - off) * _ONE).astype(np.int32)
            cv2.polylines(m, [p], False, 1, t, cv2.LINE_8, _SHIFT)

        return self.mask_of((lo[0], lo[1], hi[0], hi[1]), draw)

    # ------------------------------------------------------------------ painting

    def paint(
        self,
        rm: tuple[Region, np.ndarray] | None,
        color: Color,
        label: int = BACKGROUND,
        tex: np.ndarray | None = None,
        tex_amp: float = 0.0,
        vgrad: tuple[float, float] | None = None,
        alpha: float = 1.0,
    ) -> None:
        """Fill a mask with ``color`` (RGB, or an (h, w, 3) array over the window).

        ``tex`` is a full-canvas field in [0, 1] whose deviation from 0.5 modulates brightness by
        ``tex_amp``; ``vgrad`` multiplies by a ramp from top to bottom of the window.
        """
        if rm is None:
            return
        (sy, sx), m = rm
        col = np.asarray(color, np.float32)
        if col.ndim == 1:
            col = np.broadcast_to(col, (m.shape[0], m.shape[1], 3))
        gain = np.ones(m.shape, np.float32)
        if tex is not None and tex_amp:
            gain = gain + tex_amp * (tex[sy, sx] - 0.5) * 2.0
        if vgrad is not None:
            gain = gain * np.linspace(vgrad[0], vgrad[1], m.shape[0], dtype=np.float32)[:, None]
        region = self.img[sy, sx]
        new = col[m] * gain[m][:, None]
        if alpha < 1.0:
            new = alpha * new + (1.0 - alpha) * region[m]
        region[m] = new
        self.lab[sy, sx][m] = label

    # convenience wrappers ---------------------------------------------------------------------

    def poly(self, pts: np.ndarray, color: Color, label: int = BACKGROUND, **kw) -> None:
        self.paint(self.poly_mask(pts), color, label, **kw)

    def rect(
        self, x0: float, y0: float, x1: float, y1: float, color: Color, label: int = BACKGROUND, **kw
    ) -> None:
        self.poly(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]), color, label, **kw)

    def ellipse(
        self, cx: float, cy: float, rx: float, ry: float, color: Color, label: int = BACKGROUND, **kw
    ):
        self.paint(self.ellipse_mask(cx, cy, rx, ry), color, label, **kw)

    def line(self, pts: np.ndarray, thickness: float, color: Color, label: int = BACKGROUND, **kw) -> None:
        self.paint(self.line_mask(pts, thickness), color, label, **kw)
