"""The bow vocabulary as the model cache fits it: the ``train`` images' descriptors, seeded k-means, idf."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Annotated, Any, ClassVar

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import crop_boxes, to_tensor
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.features.bow_vocabulary import Detector, assign, describe, fit_words, idf_weights, word_counts
from lcdicd_zoo.markers import MAX_DIM, Checkpoint, Count, Limit, Min, PositiveInt, Size

log = logging.getLogger(__name__)

VOCABULARY = "vocabulary.pt"


class BowVocabTrainable:
    """``conf/model/bow_vocab.yaml``: ``words`` centres of the train role's descriptors, and their idf.

    Documents are the train images, each whole image resized to ``size`` (the crop size the feature
    describes at), so word statistics are those of crops at that scale. At most ``max_descriptors``
    of their descriptors (a seeded subset) are clustered; every descriptor counts for the idf. The
    cache key (``key``) is the detector, ``size``, ``words``, ``max_descriptors`` and ``max_iter``;
    the cache adds the benchmark's content hash, the seed and the Trainer settings (which do not
    change a vocabulary: a Trainer override gives another entry with the same words).
    """

    #: what it learns from, in a leaderboard row that cannot run it (``check_data`` decides)
    learns_from: ClassVar[str] = "train images"

    max_epochs = 1  # `train` checks the Trainer config with a model's epoch budget; a vocabulary has none

    @staticmethod
    def check_settings(settings: Mapping[str, Any], key: str) -> None:
        """Preflight: k-means needs at least one descriptor per word."""
        if settings["max_descriptors"] < settings["words"]:
            raise ConfigError(
                f"{key}.max_descriptors: {settings['max_descriptors']} is fewer than "
                f"words={settings['words']}"
            )

    def __init__(
        self,
        name: str,
        size: Size,
        words: Annotated[int, Min(2), Limit(MAX_DIM)],
        detector: Detector,  # its keys, as a config node
        max_descriptors: Count = 50000,
        max_iter: PositiveInt = 50,
        checkpoint: Checkpoint = None,
    ) -> None:
        self.name, self.checkpoint = name, checkpoint
        self.size = (int(size[0]), int(size[1]))
        self.words, self.max_descriptors, self.max_iter = int(words), int(max_descriptors), int(max_iter)
        self.detector = Detector(**dict(detector))

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        return self.settings()

    def settings(self) -> dict[str, Any]:
        """Everything the vocabulary depends on besides the benchmark and the seed."""
        return {
            "size": list(self.size),
            "words": self.words,
            "detector": asdict(self.detector),
            "max_descriptors": self.max_descriptors,
            "max_iter": self.max_iter,
        }

    def check_data(self, bench: Benchmark) -> None:
        """Train images to learn the words from, else a UserError (``train`` calls it first)."""
        if not bench.by_role("train"):
            raise UserError(f"{bench.root}: no train images to fit the bow vocabulary on")

    def describe_train(self, bench: Benchmark) -> tuple[torch.Tensor, torch.Tensor, int]:
        """Descriptors of every train image (whole, at ``size``), their image index and the image count."""
        self.check_data(bench)
        records = sorted(bench.by_role("train"), key=lambda r: r.id)
        descs, owners = [], []
        for i, rec in enumerate(records):
            image = to_tensor(bench.load_image(rec.id))[None]
            box = torch.tensor([[0.0, 0.0, float(image.shape[-1]), float(image.shape[-2])]])
            x, _ = describe(crop_boxes(image, box, self.size), self.detector)
            descs.append(x)
            owners.append(torch.full((len(x),), i, dtype=torch.long))
        return torch.cat(descs), torch.cat(owners), len(records)

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any]:
        x, owners, n_docs = self.describe_train(bench)
        if len(x) < self.words:
            raise UserError(
                f"{self.name}.words={self.words}: the {n_docs} train images give only {len(x)} "
                f"{self.detector.kind} descriptors; lower {self.name}.words or loosen the detector"
            )
        g = torch.Generator().manual_seed(int(context.seed))
        sample = x
        if len(x) > self.max_descriptors:
            sample = x[torch.randperm(len(x), generator=g)[: self.max_descriptors].sort().values]
        log.info("%s: %d words from %d of %d descriptors", self.name, self.words, len(sample), len(x))
        centres = fit_words(sample, self.words, int(context.seed), self.detector.binary, self.max_iter)
        idf = idf_weights(word_counts(assign(x, centres), owners, n_docs, self.words))
        torch.save({"centres": centres.float(), "idf": idf}, out / VOCABULARY)
        return {
            "kind": "bow_vocabulary",
            "words": self.words,
            "documents": n_docs,
            "descriptors": len(x),
            "clustered": len(sample),
        }

    @staticmethod
    def weights_file(folder: Path) -> Path:
        """The vocabulary file of ``folder`` (a cache entry or a given ``checkpoint``)."""
        return Path(folder) / VOCABULARY

    @classmethod
    def load(cls, folder: Path) -> tuple[torch.Tensor, torch.Tensor]:
        """(centres (k, d) float32, idf (k,) float64) of a fitted vocabulary folder."""
        path = cls.weights_file(folder)
        try:
            data = torch.load(path, map_location="cpu", weights_only=True)
            return data["centres"], data["idf"]
        except Exception as exc:  # noqa: BLE001 - verified bytes that do not load: report the file
            raise UserError(f"{path}: not a readable bow vocabulary ({type(exc).__name__})") from exc
