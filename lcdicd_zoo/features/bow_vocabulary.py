"""The maths of a bag of visual words: descriptors per crop, the vocabulary's k-means, tf-idf vectors.

- **Descriptors** (:func:`describe`): each crop to grey uint8 (OpenCV's ``RGB2GRAY``), then ORB
  (``cv2.ORB_create``, 256-bit binary) or SIFT (``cv2.SIFT_create``, 128 floats) keypoints and
  descriptors, one OpenCV call per crop; everything after it is batched over all the crops' descriptors.
  ORB's bits are unpacked to 0/1 floats, so the squared L2 distance of two descriptors *is* their
  Hamming distance and one code path serves both kinds.
- **Vocabulary** (:func:`fit_words`): k-means++ seeding (seeded; the next centre drawn with
  probability proportional to the squared L2 distance to the nearest chosen one, i.e. the Hamming
  distance for ORB), then Lloyd iterations until no assignment changes (or ``max_iter``). SIFT centres
  are the cluster means; ORB centres are the per-bit majority (k-majority, Grana et al. 2013, as
  DBoW2 clusters ORB; a tied bit is 0), so they stay binary and a word is assigned by Hamming
  distance. An emptied cluster keeps its centre. Distances in float64: exact for bits and for SIFT's
  integer-valued descriptors, so a seed gives the same vocabulary on any machine.
- **Words** (:func:`assign`): the nearest centre, ties to the lowest index.
- **tf-idf** (DBoW2's): ``idf_w = ln(N / n_w)`` over the ``N`` training documents, ``n_w`` the
  documents holding word ``w`` (a word in none counts as in one); a crop's ``v_w = (c_w / n) · idf_w``
  with ``c_w`` its descriptors of word ``w`` out of ``n``, then L2-normalised. A crop without
  keypoints (or whose words all have ``idf = 0``) is the zero vector: at distance 1 from every
  non-empty crop, 0 from another empty one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from lcdicd_zoo.markers import Min, NonNegativeInt, PositiveInt, Weight

CHUNK = 8192  # descriptors per distance block


@dataclass(frozen=True)
class Detector:
    """OpenCV keypoint detector and descriptor settings (``bow_vocab.detector``)."""

    kind: Literal["orb", "sift"] = "orb"
    n_features: PositiveInt = 200  # at most this many keypoints per crop (the strongest)
    fast_threshold: PositiveInt = 10  # ORB's FAST threshold
    edge_threshold: NonNegativeInt = 15  # ORB: keypoints this far from the border at least (>= patch_size)
    patch_size: Annotated[int, Min(2)] = 15  # ORB: the descriptor's patch side
    n_levels: PositiveInt = 4  # ORB: pyramid levels
    scale_factor: Annotated[float, Min(1, open=True)] = 1.2  # ORB: pyramid scale step
    contrast_threshold: Weight = 0.04  # SIFT's contrast threshold

    def __post_init__(self) -> None:
        if self.kind not in ("orb", "sift"):
            raise ValueError(f"detector.kind must be orb or sift, got {self.kind!r}")

    @property
    def binary(self) -> bool:
        return self.kind == "orb"

    @property
    def dim(self) -> int:
        """Length of one (unpacked) descriptor."""
        return 256 if self.binary else 128

    def create(self):
        if self.binary:
            return cv2.ORB_create(
                nfeatures=self.n_features,
                scaleFactor=self.scale_factor,
                nlevels=self.n_levels,
                edgeThreshold=self.edge_threshold,
                patchSize=self.patch_size,
                fastThreshold=self.fast_threshold,
            )
        return cv2.SIFT_create(nfeatures=self.n_features, contrastThreshold=self.contrast_threshold)


def to_grey_uint8(crops: torch.Tensor) -> np.ndarray:
    """(B, 3, h, w) float RGB in [0, 1] -> (B, h, w) uint8 grey (OpenCV's RGB2GRAY of the rounded bytes)."""
    rgb = (crops.detach().clamp(0, 1) * 255).round().to(torch.uint8).permute(0, 2, 3, 1).cpu().numpy()
    return np.stack([cv2.cvtColor(np.ascontiguousarray(im), cv2.COLOR_RGB2GRAY) for im in rgb])


def describe(crops: torch.Tensor, detector: Detector) -> tuple[torch.Tensor, torch.Tensor]:
    """Every crop's descriptors: ``(N, dim)`` float64 (ORB unpacked to bits) and ``(N,)`` their crop index."""
    det = detector.create()
    descs, owners = [], []
    for i, grey in enumerate(to_grey_uint8(crops)):  # OpenCV detects per image
        _, d = det.detectAndCompute(grey, None)
        if d is not None and len(d):
            descs.append(np.unpackbits(d, axis=1) if detector.binary else d)
            owners.append(np.full(len(d), i, dtype=np.int64))
    if not descs:
        return torch.zeros(0, detector.dim, dtype=torch.float64), torch.zeros(0, dtype=torch.long)
    x = torch.from_numpy(np.concatenate(descs).astype(np.float64))
    return x, torch.from_numpy(np.concatenate(owners))


def sq_distances(x: torch.Tensor, centres: torch.Tensor) -> torch.Tensor:
    """(n, d), (k, d) -> (n, k) squared L2 distances (the Hamming distance for bits)."""
    return ((x * x).sum(1, keepdim=True) - 2 * x @ centres.T + (centres * centres).sum(1)).clamp(min=0)


def assign(x: torch.Tensor, centres: torch.Tensor) -> torch.Tensor:
    """(n, d) descriptors -> (n,) the index of the nearest centre (ties: the lowest index)."""
    c = centres.to(torch.float64)
    out = [sq_distances(x[i : i + CHUNK].to(torch.float64), c).argmin(1) for i in range(0, len(x), CHUNK)]
    return torch.cat(out) if out else torch.zeros(0, dtype=torch.long)


def kmeans_pp(x: torch.Tensor, k: int, generator: torch.Generator) -> torch.Tensor:
    """k-means++ seeding: the first centre uniformly, each next with probability ∝ its squared distance
    to the nearest chosen centre (uniformly among all points when every distance is 0)."""
    n = len(x)
    first = int(torch.randint(n, (1,), generator=generator))
    centres = [first]
    nearest = sq_distances(x, x[first : first + 1])[:, 0]
    for _ in range(1, k):
        total = nearest.sum()
        probs = nearest / total if total > 0 else torch.full((n,), 1.0 / n, dtype=x.dtype)
        pick = int(torch.multinomial(probs, 1, generator=generator))
        centres.append(pick)
        nearest = torch.minimum(nearest, sq_distances(x, x[pick : pick + 1])[:, 0])
    return x[centres].clone()


def lloyd(x: torch.Tensor, centres: torch.Tensor, binary: bool, max_iter: int) -> tuple[torch.Tensor, int]:
    """Lloyd iterations from ``centres``: mean (or per-bit majority) updates until no label changes.

    Returns the centres and the number of iterations run."""
    centres = centres.clone()
    k, labels = len(centres), None
    for it in range(1, max_iter + 1):
        new = assign(x, centres)
        if labels is not None and torch.equal(new, labels):
            return centres, it - 1
        labels = new
        counts = torch.bincount(labels, minlength=k).to(x.dtype)
        sums = torch.zeros_like(centres).index_add_(0, labels, x)
        full = counts > 0  # an emptied cluster keeps its centre
        if binary:
            centres[full] = (2 * sums[full] > counts[full, None]).to(x.dtype)
        else:
            centres[full] = sums[full] / counts[full, None]
    return centres, max_iter


def fit_words(x: torch.Tensor, k: int, seed: int, binary: bool, max_iter: int) -> torch.Tensor:
    """The vocabulary: ``k`` centres of ``x`` (n, d) float64, seeded k-means++ then Lloyd."""
    if len(x) < k:
        raise ValueError(f"{len(x)} descriptors for a vocabulary of {k} words")
    g = torch.Generator().manual_seed(int(seed))
    centres, _ = lloyd(x, kmeans_pp(x, k, g), binary, max_iter)
    return centres


def word_counts(words: torch.Tensor, owners: torch.Tensor, n_docs: int, k: int) -> torch.Tensor:
    """(n,) words and their (n,) document -> (n_docs, k) counts."""
    flat = torch.bincount(owners * k + words, minlength=n_docs * k)
    return flat.reshape(n_docs, k).to(torch.float64)


def idf_weights(counts: torch.Tensor) -> torch.Tensor:
    """(N, k) word counts per training document -> (k,) ``ln(N / n_w)`` (``n_w = 0`` counts as 1)."""
    n_w = (counts > 0).sum(0).clamp(min=1).to(torch.float64)
    return torch.log(counts.shape[0] / n_w)


def tfidf(counts: torch.Tensor, idf: torch.Tensor) -> torch.Tensor:
    """(B, k) word counts per crop -> (B, k) L2-normalised tf-idf (a crop without words: zeros)."""
    n = counts.sum(1, keepdim=True)
    tf = counts / n.clamp(min=1)
    return F.normalize(tf * idf, dim=1)
