"""Homography registration (architecture §6.9): a known warp recovered, uncovered pixels masked, failures."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import torch

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.registration.homography import (
    HomographyRegistration,
    plausible,
    to_uint8,
    warp_to_query,
)


def textured(h: int = 240, w: int = 320, seed: int = 0) -> np.ndarray:
    """A uint8 RGB image with corners to match: smoothed noise plus random rectangles."""
    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur(rng.integers(0, 256, (h, w, 3)).astype(np.uint8), (0, 0), 2)
    for _ in range(25):
        x, y = int(rng.integers(0, w - 20)), int(rng.integers(0, h - 20))
        colour = [int(c) for c in rng.integers(0, 256, 3)]
        cv2.rectangle(img, (x, y), (x + int(rng.integers(6, 20)), y + int(rng.integers(6, 20))), colour, -1)
    return img


def known_homography(w: int, h: int) -> np.ndarray:
    """A 2° rotation about the centre, 2 % zoom, a (5, -3) px shift: reference -> query coordinates."""
    a = cv2.getRotationMatrix2D((w / 2, h / 2), 2.0, 1.02)
    a[:, 2] += (5.0, -3.0)
    return np.vstack([a, [0, 0, 1]])


def corner_error(h1: np.ndarray, h2: np.ndarray, w: int, h: int) -> float:
    c = np.array([[[0, 0], [w, 0], [w, h], [0, h]]], dtype=np.float64)
    return float(np.abs(cv2.perspectiveTransform(c, h1) - cv2.perspectiveTransform(c, h2)).max())


@pytest.mark.parametrize("features", ["orb", "sift", "none"])
def test_recovers_a_known_homography(features: str) -> None:
    """The query is the reference warped by a known homography: every path recovers it to < 0.25 px at
    the corners (ORB / SIFT by their features and the ECC refinement, "none" by ECC alone; ECC at half
    resolution, < 0.1 px at full). Without the refinement ORB's keypoints (coarse pyramid levels) leave
    more than a pixel at the corners."""
    ref = textured()
    truth = known_homography(320, 240)
    query = cv2.warpPerspective(ref, truth, (320, 240))
    found = HomographyRegistration(features=features)(query, ref)
    assert found.method == ("ecc" if features == "none" else "features")
    assert corner_error(found.homography, truth, 320, 240) < 0.25
    full = HomographyRegistration(features=features, ecc_scale=1.0)(query, ref)
    assert corner_error(full.homography, truth, 320, 240) < 0.1
    if features == "orb":
        coarse = HomographyRegistration(features="orb", refine=False)(query, ref)
        assert coarse.method == "features" and corner_error(coarse.homography, truth, 320, 240) > 1.0


def test_warp_masks_uncovered_pixels_and_matches_the_query() -> None:
    """Shifting by (+5, -3) leaves the query's first 5 columns and last 3 rows uncovered: they are masked
    and 0 in the warped image, never NaN; covered pixels agree with the query."""
    ref = torch.from_numpy(textured(120, 160)).permute(2, 0, 1).float() / 255
    shift = np.array([[1, 0, 5], [0, 1, -3], [0, 0, 1]], dtype=np.float64)
    warped, covered = warp_to_query(ref, shift, (120, 160))
    assert not covered[:, :5].any() and not covered[-3:, :].any()
    assert covered[:-3, 5:].all()
    assert torch.isfinite(warped).all() and warped[:, ~covered].abs().max() == 0
    assert torch.equal(warped[:, :-3, 5:], ref[:, 3:, :-5])
    assert to_uint8(ref).shape == (120, 160, 3)


def test_constant_images_fail_with_reasons() -> None:
    """No keypoints and no texture for ECC: the registration fails (homography None), saying why."""
    flat = np.full((60, 80, 3), 128, np.uint8)
    found = HomographyRegistration()(flat, flat)
    assert found.method == "failed" and found.homography is None
    assert "orb" in found.reason and "ECC" in found.reason


def test_plausibility_rule() -> None:
    """Identity and a small shift are plausible; a 3x zoom (area ratio 9 > 2) and a fold are not."""
    assert plausible(np.eye(3), 80, 60, 2.0)
    assert plausible(np.array([[1, 0, 4], [0, 1, 2], [0, 0, 1.0]]), 80, 60, 2.0)
    assert not plausible(np.diag([3.0, 3.0, 1.0]), 80, 60, 2.0)
    assert not plausible(
        np.array([[1, 0, 0], [0, 1, 0], [0.02, 0, 1.0]]), 80, 60, 2.0
    )  # horizon inside the image
    assert not plausible(np.full((3, 3), np.nan), 80, 60, 2.0)


def test_unknown_or_missing_feature_types_are_refused() -> None:
    with pytest.raises(ConfigError, match="registration.features must be one of"):
        HomographyRegistration(features="surf")
    if not hasattr(cv2, "AKAZE_create"):
        with pytest.raises(ConfigError, match="no AKAZE"):
            HomographyRegistration(features="akaze")
