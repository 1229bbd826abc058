"""Images as tensors: the one conversion every consumer uses (no Lightning, no Dataset)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
import torch


def to_tensor(rgb: np.ndarray, image_size: Sequence[int] | None = None) -> torch.Tensor:
    """RGB uint8 (H, W, 3) -> float (3, h, w) in [0, 1], resized (area interpolation) to (h, w) if given."""
    if image_size is not None:
        h, w = int(image_size[0]), int(image_size[1])
        if rgb.shape[:2] != (h, w):
            rgb = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    return torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1).float().div_(255.0)
