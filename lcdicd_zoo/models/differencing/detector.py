"""The classical differencing baselines as change detectors (architecture §6.8, §6.10).

``method=pixel_diff`` and ``method=aligned_diff`` are :class:`PixelDiffDetector` without and with a
registration; ``ssim_diff``, ``cva`` and ``pca_kmeans`` the other classes. All of them compare the
query with its references through :class:`~lcdicd_zoo.models.reference.detector.ReferenceDetector`.
"""

from __future__ import annotations

from typing import Any

from torch import Tensor

from lcdicd_zoo.markers import Positive, PositiveInt
from lcdicd_zoo.models.differencing import batched as bat
from lcdicd_zoo.models.differencing.pca_kmeans import pca_kmeans_score
from lcdicd_zoo.models.differencing.pixel import change_magnitude, cva_score, pixel_difference
from lcdicd_zoo.models.differencing.ssim import ssim_change
from lcdicd_zoo.models.reference.detector import ReferenceDetector
from lcdicd_zoo.registration.homography import HomographyRegistration
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval


class PixelDiffDetector(ReferenceDetector):
    """LoC = ``|G_σ * (n(q) − n(r))|₂``: per-image colour standardisation, Gaussian smoothing, channel L2."""

    def __init__(
        self,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        sigma: Positive = 1.0,
        normalize: bool = True,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
        batched: bool = False,
    ) -> None:
        super().__init__(retrieval, pooling, registration, uncovered_loc, batched)
        self.sigma, self.normalize = float(sigma), bool(normalize)

    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        return pixel_difference(query, reference, covered, self.sigma, self.normalize)

    def batch_loc(self, query: Tensor, references: Tensor, covered: Tensor | None) -> Tensor:
        return bat.pixel_difference(query, references, covered, self.sigma, self.normalize)


class SSIMDiffDetector(ReferenceDetector):
    """LoC = ``1 − SSIM`` (Gaussian window σ = 1.5, 11 × 11, C1 = (0.01 L)², C2 = (0.03 L)², L = 1)."""

    def __init__(
        self,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        sigma: Positive = 1.5,
        radius: PositiveInt = 5,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
        batched: bool = False,
    ) -> None:
        super().__init__(retrieval, pooling, registration, uncovered_loc, batched)
        self.sigma, self.radius = float(sigma), int(radius)

    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        return ssim_change(query, reference, covered, sigma=self.sigma, radius=self.radius)

    def batch_loc(self, query: Tensor, references: Tensor, covered: Tensor | None) -> Tensor:
        return bat.ssim_change(query, references, covered, sigma=self.sigma, radius=self.radius)


class CVADetector(ReferenceDetector):
    """LoC = CVA magnitude ``|n(q) − n(r)|`` divided by its Otsu threshold (1 = the automatic boundary)."""

    def __init__(
        self,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        normalize: bool = True,
        bins: PositiveInt = 256,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
        batched: bool = False,
    ) -> None:
        super().__init__(retrieval, pooling, registration, uncovered_loc, batched)
        self.normalize, self.bins = bool(normalize), int(bins)

    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        return cva_score(query, reference, covered, self.normalize, self.bins)

    def batch_loc(self, query: Tensor, references: Tensor, covered: Tensor | None) -> Tensor:
        return bat.cva_score(query, references, covered, self.normalize, self.bins)


class PCAKMeansDetector(ReferenceDetector):
    """LoC = Celik's PCA-k-means soft score on the CVA magnitude image (block ``h``, ``S`` components)."""

    def __init__(
        self,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        block: PositiveInt = 5,
        n_components: PositiveInt = 3,
        iterations: PositiveInt = 30,
        normalize: bool = True,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
        batched: bool = False,
    ) -> None:
        super().__init__(retrieval, pooling, registration, uncovered_loc, batched)
        self.block, self.n_components, self.iterations = int(block), int(n_components), int(iterations)
        self.normalize = bool(normalize)

    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        d = change_magnitude(query, reference, covered, self.normalize)
        return pca_kmeans_score(d, covered, self.block, self.n_components, self.iterations)

    def batch_loc(self, query: Tensor, references: Tensor, covered: Tensor | None) -> Tensor:
        d = bat.change_magnitude(query, references, covered, self.normalize)
        return bat.pca_kmeans_score(d, covered, self.block, self.n_components, self.iterations)
