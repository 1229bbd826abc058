"""``feature=bow``: a bag of visual words per crop (ORB or SIFT words, tf-idf, L2-normalised), as DBoW2."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from lcdicd_zoo.context import LearnedWeights, RunContext
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.bow_vocabulary import assign, describe, tfidf, word_counts
from lcdicd_zoo.features.learned import LearnedFeature


class BowFeature(LearnedFeature):
    """Crops at the vocabulary's ``size``; feature = the ``words``-long tf-idf histogram
    (:mod:`lcdicd_zoo.features.bow_vocabulary`; a crop without keypoints: the zero vector).

    ``prepare`` takes the vocabulary from ``bow_vocab.checkpoint``, else the model cache for this
    benchmark and config, else fits it on the train images (unless ``eval.train_missing=false``).
    """

    #: why ``export feature=bow`` is refused (docs/architecture.md §10)
    export_refusal = (
        "feature=bow cannot be exported: its keypoints and descriptors come from OpenCV (ORB / SIFT), "
        "which an ONNX graph cannot hold; hog, colour_hist, thumbnail, torchvision and generic_ae can"
    )

    def __init__(self, vocabulary: LearnedWeights) -> None:
        super().__init__(vocabulary)
        self.vocabulary = vocabulary
        self.input_size, self.dim = vocabulary.size, vocabulary.words
        self.centres: torch.Tensor | None = None
        self.idf: torch.Tensor | None = None

    def use(self, loaded: Any, folder: Path, context: RunContext) -> None:
        self.centres, self.idf = loaded
        if self.centres.shape != (self.dim, self.vocabulary.detector.dim):
            raise UserError(f"{folder}: vocabulary does not match {self.vocabulary.name} in the config")

    def fingerprint(self) -> dict[str, Any]:
        # its own keys (not LearnedFeature's): the map-feature cache keys of bow stay what they were
        if self.weights_digest is None:
            raise RuntimeError("prepare() first: the fingerprint includes the vocabulary")
        settings = self.vocabulary.settings()
        return {
            "name": "bow",
            "vocabulary": self.weights_digest,
            "detector": settings["detector"],
            "size": settings["size"],
        }

    @torch.no_grad()
    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        if self.centres is None or self.idf is None:
            raise RuntimeError("prepare() first: no vocabulary loaded")
        x, owners = describe(crops, self.vocabulary.detector)  # one OpenCV call per crop
        counts = word_counts(assign(x, self.centres), owners, crops.shape[0], self.dim)
        return tfidf(counts, self.idf).to(device=crops.device, dtype=crops.dtype)
