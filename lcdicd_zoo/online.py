"""LCD-ICD inside a SLAM loop: a growing map of keyframes, asked per frame "where am I, what changed".

:class:`SLAMMap` is built from the same configs as ``eval`` (:meth:`SLAMMap.from_config` takes the
same overrides) and searches through the same detector path (``LCDICDDetector.locate``), so a query
equals the offline ``predict`` on the same map. ``save`` / ``load`` write a versioned folder atomically
and refuse a map made with another feature extractor or proposal method (docs/architecture.md §6.13).
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch import Tensor

from lcdicd_zoo.configs import config_dir, fingerprint, to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals.base import prepare_proposal
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.store.outputs import publish, temp_folder, why_not_replaceable

FORMAT_VERSION = 1
MANIFEST = "manifest.json"
FEATURES = "features.pt"


def _saved_map_files(folder: Path) -> set[str] | None:
    """The files a saved map may hold, when ``folder``'s manifest is a saved map's; else None."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return {MANIFEST, FEATURES} if isinstance(manifest, dict) and "format_version" in manifest else None


@dataclass
class Result:
    """One query's answer: hypotheses best first (map ids), their NBNN scores, the LoC map, timings."""

    hypotheses: Tensor  # (Y,) long map ids; empty on an empty map
    scores: Tensor  # (Y,) float, lower = more similar
    loc: Tensor | None  # (H, W) float LoC at the image's size; None on an empty map
    timings: dict[str, float] = field(default_factory=dict)  # seconds: features, lcd, icd (+ add)


def compose_eval(overrides: Sequence[str] = ()) -> DictConfig:
    """The ``eval`` config with ``overrides``, as ``python -m lcdicd_zoo eval <overrides>`` composes it."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        return compose("eval", overrides=list(overrides))


def _as_image(image: Tensor | np.ndarray) -> Tensor:
    """(H, W, 3) uint8 RGB (a camera frame) or (3, H, W) float in [0, 1]."""
    return to_tensor(image) if isinstance(image, np.ndarray) else image


class SLAMMap:
    """A map that grows by ``add`` and is searched by ``query`` through ``detector``'s map index."""

    def __init__(self, detector: LCDICDDetector, benchmark: Benchmark | None = None) -> None:
        self.detector = detector
        self.benchmark = benchmark  # the benchmark the feature was prepared on (None: training-free)
        self.meta: dict[int, Any] = {}
        self._next_id = 0

    @classmethod
    def from_config(cls, overrides: Sequence[str] = ()) -> SLAMMap:
        """``method.lcdicd`` of the eval config with ``overrides``; its feature prepared on ``data``'s
        benchmark (a learned feature is found in the model cache or trained, as ``eval`` does)."""
        cfg = compose_eval(overrides)
        detector = instantiate(cfg.method.lcdicd)
        bench, _ = load_from_config(cfg.data)
        context = RunContext(
            seed=int(cfg.seed),
            device=str(cfg.eval.device),
            train_missing=bool(cfg.eval.train_missing),
            trainer=to_plain(cfg.trainer),
            cache_dir=cfg.cache_dir,
        )
        prepare_proposal(detector.proposal, bench, context)  # a proposal network (detector) loads here
        detector.feature.prepare(bench, context)
        detector.feature.to(context.device)
        return cls(detector, bench)

    @property
    def num_images(self) -> int:
        return self.detector.index.num_images

    def add(self, image: Tensor | np.ndarray, meta: Any = None) -> int:
        """Encode ``image`` (proposals + features) into the map; its new id."""
        _, feats = self.detector.encode(_as_image(image))  # any part count: the map becomes ragged
        return self._add_feats(feats, meta)

    def _add_feats(self, feats: Tensor, meta: Any) -> int:
        new_id = self._next_id
        self.detector.index.add(FeatureDatabase(torch.tensor([new_id]), feats[None].cpu()))
        self.meta[new_id], self._next_id = meta, new_id + 1
        return new_id

    def query(self, image: Tensor | np.ndarray, k: int | None = None) -> Result:
        """The ``k`` (default: the config's ``n_hypotheses``) best map images and the LoC map."""
        image = _as_image(image)
        if self.num_images == 0:
            return Result(torch.empty(0, dtype=torch.long), torch.empty(0), None)
        pred = self.detector.locate(image, n_hypotheses=k)
        return Result(pred.hypothesis_ids, pred.hypothesis_scores, pred.loc, pred.timings)

    def query_and_add(self, image: Tensor | np.ndarray, meta: Any = None, k: int | None = None) -> Result:
        """``query`` against the map so far, then ``add`` the image (one feature extraction)."""
        result = self.query(image, k)
        t0 = time.perf_counter()
        self.add(image, meta)
        result.timings["add"] = time.perf_counter() - t0
        return result

    def _fingerprints(self) -> dict[str, Any]:
        return {
            "feature": self.detector.feature.fingerprint(),
            "proposal": fingerprint(self.detector.proposal),
        }

    def save(self, folder: str | Path) -> Path:
        """Write the map to ``folder`` atomically (a sibling temporary folder renamed into place). An
        existing ``folder`` is replaced only when it is empty or a saved map holding nothing else; any
        other folder or a file there is refused (docs/architecture.md §9.1)."""
        folder = Path(folder)
        problem = why_not_replaceable(folder, "SLAMMap.save", _saved_map_files)
        if problem is not None:
            raise UserError(f"SLAMMap.save: {problem}; name another folder")
        tmp = temp_folder(folder)
        try:
            db = self.detector.index.database
            if db is not None:
                data = {"ids": db.ids.cpu(), "feats": db.feats.cpu()}
                if db.valid is not None:  # a ragged map: which part slots are real
                    data["valid"] = db.valid.cpu()
                torch.save(data, tmp / FEATURES)
            manifest = {
                "format_version": FORMAT_VERSION,
                **self._fingerprints(),
                "num_images": self.num_images,
                "next_id": self._next_id,
                "meta": {str(k): v for k, v in self.meta.items()},
            }
            (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True))
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return publish(tmp, folder, None)

    @classmethod
    def load(cls, folder: str | Path, overrides: Sequence[str] | SLAMMap = ()) -> SLAMMap:
        """The map saved in ``folder``, searched with the config ``overrides`` (or an existing map's
        detector); a map saved with another feature or proposal config is refused."""
        target = overrides if isinstance(overrides, SLAMMap) else cls.from_config(overrides)
        folder = Path(folder)
        manifest = json.loads((folder / MANIFEST).read_text())
        if manifest.get("format_version") != FORMAT_VERSION:
            raise ConfigError(
                f"{folder}: map format version {manifest.get('format_version')}, this package reads "
                f"{FORMAT_VERSION}: rebuild the map"
            )
        here = json.loads(json.dumps(target._fingerprints()))
        for key in ("feature", "proposal"):
            if manifest[key] != here[key]:
                raise ConfigError(
                    f"{folder}: the map was built with {key} {manifest[key]}, this config has {here[key]}; "
                    f"load it with the config it was built with, or rebuild the map"
                )
        slam = cls(target.detector, target.benchmark)
        slam.detector.index.database = None
        if (folder / FEATURES).is_file():
            payload = torch.load(folder / FEATURES, weights_only=True)
            slam.detector.index.build(FeatureDatabase(payload["ids"], payload["feats"], payload.get("valid")))
        slam.meta = {int(k): v for k, v in manifest["meta"].items()}
        slam._next_id = int(manifest["next_id"])
        return slam
