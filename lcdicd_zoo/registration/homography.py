"""Registering a reference to its query with a homography (OpenCV), and warping it (architecture §6.9).

1. Keypoints and binary (ORB, AKAZE) or float (SIFT) descriptors on both grey images; brute-force
   2-NN matching with Lowe's ratio test; ``cv2.findHomography`` with RANSAC. Accepted when it keeps
   at least ``min_inliers`` inliers and the homography is plausible (below). With ``refine``, ECC
   started from it refines it (keypoints on coarse pyramid levels leave pixels of error at the
   corners); the refinement is kept when it converges with a correlation of at least
   ``ecc_min_correlation``, stays plausible and moves no corner more than ``max_refine_px``.
2. Otherwise ECC (``cv2.findTransformECC``, homography motion, from the identity), accepted when it
   converges with a correlation of at least ``ecc_min_correlation`` and a plausible homography.
   ECC (both uses) runs at ``ecc_scale`` of the resolution (0.5: about 4x faster, ~0.1 px of the
   full-resolution result on the test warp).
3. Otherwise the registration failed: the caller falls back to the unaligned reference.

Plausible: the reference's corners map to a convex quadrilateral whose area is within
``[1 / max_area_ratio, max_area_ratio]`` of the image's. The homography maps reference pixel
coordinates to query pixel coordinates. Pixels of the query that the warped reference does not
cover (fully) are marked uncovered in the mask :func:`warp_to_query` returns.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass
from typing import Annotated, Literal, NamedTuple

import cv2
import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import Max, Min, Positive, PositiveInt, Weight

Features = Literal["orb", "akaze", "sift", "none"]
Estimator = Literal["ransac", "magsac"]
FEATURES = typing.get_args(Features)
#: the robust homography estimators of ``cv2.findHomography``: RANSAC (today's) or USAC's MAGSAC++
ESTIMATORS = dict(zip(typing.get_args(Estimator), (cv2.RANSAC, cv2.USAC_MAGSAC), strict=True))


class Keypoints(NamedTuple):
    """One grey image's keypoints and descriptors (None when it has none): computed once per image
    and reused for every pair it is in (the query against each hypothesis, a map image in many queries)."""

    points: tuple  # cv2.KeyPoint, as detectAndCompute returns them
    descriptors: np.ndarray | None


class Registration(NamedTuple):
    homography: np.ndarray | None  # (3, 3) float64, reference -> query pixel coordinates; None = failed
    method: str  # "features" | "ecc" | "failed"
    inliers: int  # RANSAC inliers of the feature path (0 when it was not used or failed early)
    reason: str  # why the feature path (and ECC) failed, "" when it succeeded


def grey(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)


def plausible(homography: np.ndarray, width: int, height: int, max_area_ratio: float) -> bool:
    """The image's corners map to a convex quadrilateral of plausible area (see the module docstring)."""
    if not np.all(np.isfinite(homography)):
        return False
    corners = np.array([[0, 0], [width, 0], [width, height], [0, height]], dtype=np.float64)
    pts = cv2.perspectiveTransform(corners[None], homography)[0]
    if not np.all(np.isfinite(pts)):
        return False
    if not cv2.isContourConvex(pts.astype(np.float32)):
        return False
    ratio = abs(cv2.contourArea(pts.astype(np.float32))) / float(width * height)
    return 1.0 / max_area_ratio <= ratio <= max_area_ratio


@dataclass(frozen=True)
class HomographyRegistration:
    """Feature + RANSAC homography with an ECC fallback; ``features="none"`` goes to ECC directly."""

    features: Features = "orb"
    max_features: PositiveInt = 2000
    ratio: Annotated[float, Min(0, open=True), Max(1)] = 0.8  # Lowe's ratio test
    ransac_px: Positive = 3.0
    min_inliers: PositiveInt = 15
    ecc: bool = True
    ecc_iterations: PositiveInt = 50
    ecc_eps: Positive = 1e-4
    ecc_min_correlation: Annotated[float, Min(-1), Max(1)] = 0.5
    max_area_ratio: Annotated[float, Min(1)] = 2.0
    refine: bool = True
    max_refine_px: Weight = 8.0
    ecc_scale: Annotated[float, Min(0, open=True), Max(1)] = 0.5
    estimator: Estimator = "ransac"
    max_iters: PositiveInt = 2000

    def __post_init__(self) -> None:
        if self.features not in FEATURES:
            raise ConfigError(f"registration.features must be one of {FEATURES}, got {self.features!r}")
        if self.estimator not in ESTIMATORS:
            raise ConfigError(
                f"registration.estimator must be one of {tuple(ESTIMATORS)}, got {self.estimator!r}"
            )
        if self.max_iters < 1:
            raise ConfigError(f"registration.max_iters must be >= 1, got {self.max_iters}")
        if self.features == "akaze" and not hasattr(cv2, "AKAZE_create"):
            raise ConfigError(
                f"registration.features=akaze: this OpenCV ({cv2.__version__}) has no AKAZE in its core "
                "(OpenCV 5 moved it out); use features=orb or features=sift"
            )

    def _detector(self):  # noqa: ANN202 - an OpenCV Feature2D
        if self.features == "orb":
            return cv2.ORB_create(nfeatures=self.max_features), cv2.NORM_HAMMING
        if self.features == "akaze":
            return cv2.AKAZE_create(), cv2.NORM_HAMMING
        return cv2.SIFT_create(nfeatures=self.max_features), cv2.NORM_L2

    def keypoints(self, grey: np.ndarray) -> Keypoints:
        """The keypoints and descriptors of a grey uint8 image (deterministic: same image, same set)."""
        points, descriptors = self._detector()[0].detectAndCompute(grey, None)
        return Keypoints(tuple(points), descriptors)

    def by_features(
        self,
        query: np.ndarray,
        reference: np.ndarray,
        query_keypoints: Keypoints | None = None,
        reference_keypoints: Keypoints | None = None,
    ) -> tuple[np.ndarray | None, int, str]:
        """(homography or None, inliers, reason) of the feature + RANSAC path on grey uint8 images;
        keypoints given are those of the image (:meth:`keypoints`), computed here when not."""
        norm = self._detector()[1]
        kq, dq = query_keypoints or self.keypoints(query)
        kr, dr = reference_keypoints or self.keypoints(reference)
        if dq is None or dr is None or len(kq) < 4 or len(kr) < 4:
            return None, 0, f"{self.features}: too few keypoints ({len(kq)} / {len(kr)})"
        pairs = cv2.BFMatcher(norm).knnMatch(dr, dq, k=2)
        good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < self.ratio * p[1].distance]
        if len(good) < max(4, self.min_inliers):
            return None, 0, f"{self.features}: {len(good)} matches pass the ratio test (< {self.min_inliers})"
        src = np.float32([kr[m.queryIdx].pt for m in good]).reshape(-1, 1, 2)
        dst = np.float32([kq[m.trainIdx].pt for m in good]).reshape(-1, 1, 2)
        h, inlier_mask = cv2.findHomography(
            src, dst, ESTIMATORS[self.estimator], self.ransac_px, maxIters=self.max_iters
        )
        inliers = int(inlier_mask.sum()) if inlier_mask is not None else 0
        if h is None or inliers < self.min_inliers:
            return None, inliers, f"{self.features}: {inliers} RANSAC inliers (< {self.min_inliers})"
        if not plausible(h, query.shape[1], query.shape[0], self.max_area_ratio):
            return None, inliers, f"{self.features}: implausible homography"
        return h, inliers, ""

    def by_ecc(
        self, query: np.ndarray, reference: np.ndarray, init: np.ndarray | None = None
    ) -> tuple[np.ndarray | None, str]:
        """(homography or None, reason) of ECC on grey images, started from ``init`` (else the identity).

        ECC runs on both images resized by ``ecc_scale`` (area interpolation); the homography is
        mapped to full-resolution pixel coordinates with ``S⁻¹ H S``, ``S`` the pixel-centre-exact
        scaling ``x' = s x + (s − 1) / 2``.
        """
        s = float(self.ecc_scale)
        scale = np.array([[s, 0, (s - 1) / 2], [0, s, (s - 1) / 2], [0, 0, 1]])
        if s != 1.0:
            size = (max(1, round(query.shape[1] * s)), max(1, round(query.shape[0] * s)))
            query = cv2.resize(query, size, interpolation=cv2.INTER_AREA)
            reference = cv2.resize(reference, size, interpolation=cv2.INTER_AREA)
        if init is None:
            warp = np.eye(3, dtype=np.float32)
        else:  # ECC's warp maps query -> reference coordinates: the inverse of ours
            inv = np.linalg.inv(scale @ init @ np.linalg.inv(scale))
            warp = (inv / inv[2, 2]).astype(np.float32)
        criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, self.ecc_iterations, self.ecc_eps)
        try:
            cc, warp = cv2.findTransformECC(
                query.astype(np.float32),
                reference.astype(np.float32),
                warp,
                cv2.MOTION_HOMOGRAPHY,
                criteria,
                None,
                5,
            )
        except cv2.error as exc:
            return None, f"ECC: {str(exc).strip().splitlines()[-1][:120]}"
        if not np.isfinite(cc) or cc < self.ecc_min_correlation:
            return None, f"ECC: correlation {cc:.2f} (< {self.ecc_min_correlation})"
        try:
            h = np.linalg.inv(scale) @ np.linalg.inv(warp.astype(np.float64)) @ scale
        except np.linalg.LinAlgError:
            return None, "ECC: singular warp"
        full = (round(query.shape[1] / s), round(query.shape[0] / s))
        if not plausible(h, full[0], full[1], self.max_area_ratio):
            return None, "ECC: implausible homography"
        return h / h[2, 2], ""

    def __call__(
        self,
        query_rgb: np.ndarray,
        reference_rgb: np.ndarray,
        query_keypoints: Keypoints | None = None,
        reference_keypoints: Keypoints | None = None,
    ) -> Registration:
        """Register ``reference_rgb`` to ``query_rgb`` (uint8 (H, W, 3) RGB arrays of one size); the
        images' :meth:`keypoints` (of their grey versions) may be given, so that each is found once."""
        q, r = grey(query_rgb), grey(reference_rgb)
        reasons = []
        inliers = 0
        if self.features != "none":
            h, inliers, why = self.by_features(q, r, query_keypoints, reference_keypoints)
            if h is not None:
                if self.ecc and self.refine:
                    refined, _ = self.by_ecc(q, r, init=h)
                    if (
                        refined is not None
                        and corner_shift(refined, h, q.shape[1], q.shape[0]) <= self.max_refine_px
                    ):
                        h = refined
                return Registration(h, "features", inliers, "")
            reasons.append(why)
        if self.ecc:
            h, why = self.by_ecc(q, r)
            if h is not None:
                return Registration(h, "ecc", inliers, "; ".join(reasons))
            reasons.append(why)
        return Registration(None, "failed", inliers, "; ".join(reasons))


def corner_shift(h1: np.ndarray, h2: np.ndarray, width: int, height: int) -> float:
    """The largest distance in pixels between where ``h1`` and ``h2`` put the image's corners."""
    c = np.array([[[0, 0], [width, 0], [width, height], [0, height]]], dtype=np.float64)
    return float(
        np.linalg.norm(cv2.perspectiveTransform(c, h1) - cv2.perspectiveTransform(c, h2), axis=2).max()
    )


def to_uint8(image: Tensor) -> np.ndarray:
    """(3, H, W) float in [0, 1] -> (H, W, 3) uint8 RGB."""
    return (image.clamp(0, 1) * 255).round().to(torch.uint8).permute(1, 2, 0).contiguous().numpy()


def warp_to_query(reference: Tensor, homography: np.ndarray, size: tuple[int, int]) -> tuple[Tensor, Tensor]:
    """The reference (3, h, w) warped into the query frame ``size`` = (H, W): (image (3, H, W), covered).

    Bilinear sampling; a query pixel is covered when its whole bilinear footprint lies inside the
    reference (the warped all-ones image is 1 there); uncovered pixels are 0 in the image.
    """
    hh, ww = size
    src = reference.permute(1, 2, 0).contiguous().numpy().astype(np.float32)
    warped = cv2.warpPerspective(src, homography, (ww, hh), flags=cv2.INTER_LINEAR, borderValue=0)
    ones = np.ones(src.shape[:2], dtype=np.float32)
    cover = cv2.warpPerspective(ones, homography, (ww, hh), flags=cv2.INTER_LINEAR, borderValue=0)
    covered = torch.from_numpy(cover >= 1.0 - 1e-4)
    image = torch.from_numpy(warped.reshape(hh, ww, -1)).permute(2, 0, 1).to(reference.dtype)
    return image * covered, covered
