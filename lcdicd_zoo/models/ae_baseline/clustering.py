"""Image descriptors for k-means over the map, and the seeded k-means itself.

Descriptors (``ae_baseline.descriptor.kind``):

- ``thumbnail``: the image resized (area interpolation) to ``size`` (H, W), RGB in [0, 1], flattened.
  Training-free; clusters follow layout and season appearance.
- ``generic_ae``: the generic AE's bottleneck feature of the whole image (L2-normalised), from the
  weights the generic AE's ``train`` exported (trained first if missing).
"""

from __future__ import annotations

import typing
from collections.abc import Sequence
from typing import Literal, TypedDict

import cv2
import numpy as np
import torch
from sklearn.cluster import KMeans

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import PositiveInt, Size
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder

DescriptorKind = Literal["thumbnail", "generic_ae"]
DESCRIPTORS = typing.get_args(DescriptorKind)


class Descriptor(TypedDict):
    """``ae_baseline.descriptor``: what k-means clusters the map images by."""

    kind: DescriptorKind
    size: Size


class KMeansSettings(TypedDict):
    """``ae_baseline.kmeans``: scikit-learn's restarts and iterations."""

    n_init: PositiveInt
    max_iter: PositiveInt


def thumbnail(rgb: np.ndarray, size: Sequence[int]) -> np.ndarray:
    h, w = int(size[0]), int(size[1])
    return (cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0).reshape(-1)


@torch.no_grad()
def ae_descriptors(net: ConvAutoencoder, images: Sequence[np.ndarray], batch_size: int = 32) -> np.ndarray:
    net.eval()
    out = []
    for i in range(0, len(images), batch_size):
        batch = torch.stack([to_tensor(im, net.input_size) for im in images[i : i + batch_size]])
        out.append(net.encode(batch, normalize=True).numpy())
    return np.concatenate(out).astype(np.float32)


def describe(
    images: Sequence[np.ndarray], kind: str, size: Sequence[int], net: ConvAutoencoder | None = None
) -> np.ndarray:
    """(n, D) float32 descriptors of RGB uint8 images."""
    if kind == "thumbnail":
        return np.stack([thumbnail(im, size) for im in images])
    if kind == "generic_ae":
        if net is None:
            raise ConfigError("ae_baseline.descriptor.kind=generic_ae needs the generic AE's weights")
        return ae_descriptors(net, images)
    raise ConfigError(f"ae_baseline.descriptor.kind must be one of {DESCRIPTORS}, got {kind!r}")


def fit_kmeans(
    descriptors: np.ndarray, k: int, seed: int, n_init: int = 10, max_iter: int = 300, what: str = "map"
) -> tuple[np.ndarray, np.ndarray]:
    """Seeded k-means++ (scikit-learn): (labels (n,), centroids (k, D)). Every cluster ends non-empty.

    scikit-learn's Lloyd iterations relocate any emptied centre to a far point, so a fitted model
    always has k non-empty clusters when n >= k; k > n is refused here with a clear message.
    """
    n = len(descriptors)
    if k < 1:
        raise ConfigError(f"ae_baseline.k must be >= 1, got {k}")
    if k > n:
        raise ConfigError(f"ae_baseline.k={k} clusters but only {n} {what} images to cluster; lower k")
    km = KMeans(n_clusters=k, init="k-means++", n_init=n_init, max_iter=max_iter, random_state=seed)
    labels = km.fit_predict(descriptors.astype(np.float64))
    counts = np.bincount(labels, minlength=k)
    if (counts == 0).any():  # defensive: never train an AE on nothing
        raise ConfigError(f"k-means left clusters {np.flatnonzero(counts == 0).tolist()} empty for {what}")
    return labels.astype(np.int64), km.cluster_centers_.astype(np.float32)


def nearest_centroid(descriptor: np.ndarray, centroids: np.ndarray) -> int:
    return int(np.argmin(((centroids - descriptor[None, :]) ** 2).sum(axis=1)))


def session_groups(bench: Benchmark, variant: str) -> dict[str, list[int]]:
    """Map image ids per training group: one group ``all`` (generic) or one per reference season."""
    maps = sorted(bench.by_role("map"), key=lambda r: r.id)
    if variant == "generic":
        return {"all": [r.id for r in maps]}
    if variant == "season_specific":
        groups: dict[str, list[int]] = {}
        for r in maps:
            groups.setdefault(r.session, []).append(r.id)
        return groups
    raise ConfigError(f"ae_baseline.variant must be 'generic' or 'season_specific', got {variant!r}")
