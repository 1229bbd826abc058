"""LCD-ICD inside a SLAM loop: a growing map of keyframes, asked per frame "where am I, what changed".

:class:`SLAMMap` is built from the same configs as ``eval`` (:meth:`SLAMMap.from_config` takes the
same overrides) and searches through the same detector path (``LCDICDDetector.locate``), so a query
equals the offline ``predict`` on the same map. ``save`` / ``load`` write a versioned folder atomically
and refuse a map made with another feature extractor or proposal method (docs/architecture.md §6.13);
``load`` verifies the save first, as the cache verifies its entries (the sha256 and size of each file
the manifest lists, the features' shapes, dimension and count against the manifest), and refuses a
damaged one with a :class:`MapError` naming the file. Frames of every common layout are converted by
:func:`as_frame` or refused with a :class:`FrameError` naming what is wrong.
"""

from __future__ import annotations

import json
import numbers
import shutil
import time
import warnings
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

from lcdicd_zoo.configs import config_dir
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals.base import prepare_proposal
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.store.entry import check_files, file_records
from lcdicd_zoo.store.keys import fingerprint
from lcdicd_zoo.store.outputs import publish, temp_folder, why_not_replaceable
from lcdicd_zoo.training import run_context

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


class FrameError(UserError, ValueError):
    """A frame ``SLAMMap`` cannot read as an image: the message says what it got."""


class MapError(UserError):
    """A saved map folder that cannot be loaded as it is (missing, damaged, inconsistent)."""


CHANNELS = (1, 3, 4)  # grey, RGB, RGBA (alpha dropped)
SCALES = {torch.uint8: 255.0}  # integer frames: the value of full intensity


def as_frame(image: Tensor | np.ndarray) -> Tensor:
    """A frame as the (3, H, W) float RGB image in [0, 1] the detector reads.

    Layouts: (H, W) grey; (H, W, C) or (C, H, W) with C = 1 (grey), 3 (RGB) or 4 (RGBA, alpha dropped),
    numpy array or torch tensor alike: the axis of 1, 3 or 4 is the channel axis. A shape whose first
    and last axes both could be (``(3, 4, 3)``) is ambiguous and refused, as is one where neither can.
    Values: uint8 (0..255), uint16 (0..65535), or float in [0, 1]; a float frame outside [0, 1] (a
    0..255 float image) or not finite, another dtype, an empty frame or a batch is refused
    (:class:`FrameError`, one line).
    """
    if isinstance(image, np.ndarray):
        if image.dtype == np.uint16:  # torch reads no uint16 array: widen, scale by 65535 below
            t, scale = torch.from_numpy(image.astype(np.int32)), 65535.0
        elif image.dtype == np.uint8 or image.dtype.kind == "f":
            t, scale = torch.from_numpy(np.ascontiguousarray(image)), None
        else:
            raise FrameError(
                f"frame: dtype {image.dtype} is not an image's (uint8, uint16 or float in [0, 1])"
            )
    elif isinstance(image, Tensor):
        t, scale = image.detach(), None
        if t.dtype != torch.uint8 and not t.dtype.is_floating_point:
            raise FrameError(f"frame: dtype {t.dtype} is not an image's (uint8 or float in [0, 1])")
    else:
        raise FrameError(f"frame: expected a numpy array or a torch tensor, got {type(image).__name__}")
    shape = tuple(t.shape)
    if t.ndim not in (2, 3):
        raise FrameError(
            f"frame: expected (H, W), (H, W, C) or (C, H, W), got shape {shape}"
            + (" (a batch? pass one frame at a time)" if t.ndim == 4 else "")
        )
    if t.numel() == 0:
        raise FrameError(f"frame: empty, shape {shape}")
    if t.ndim == 2:
        t = t[None]
    elif shape[0] in CHANNELS and shape[-1] in CHANNELS:
        raise FrameError(f"frame: shape {shape} is ambiguous: (H, W, C) or (C, H, W)?")
    elif shape[-1] in CHANNELS:
        t = t.permute(2, 0, 1)
    elif shape[0] not in CHANNELS:
        raise FrameError(f"frame: shape {shape} has no channel axis of 1, 3 or 4 (grey, RGB, RGBA)")
    scale = scale or SCALES.get(t.dtype)
    if scale is not None:
        t = t.float().div_(scale)
    else:
        t = t.float()
        if not bool(torch.isfinite(t).all()):
            raise FrameError("frame: holds NaN or infinite values")
        lo, hi = float(t.min()), float(t.max())
        if lo < 0.0 or hi > 1.0:
            raise FrameError(
                f"frame: a float frame holds values in [0, 1], got [{lo:g}, {hi:g}] (a 0..255 image is uint8)"
            )
    if t.shape[0] == 1:
        t = t.expand(3, -1, -1)
    return t[:3].contiguous()


def _check_k(k: Any) -> int | None:
    """``k`` hypotheses: a positive int, or None for the config's ``n_hypotheses``."""
    if k is None:
        return None
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1:
        raise ConfigError(f"k: expected a positive int (or None: the config's n_hypotheses), got {k!r}")
    return int(k)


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
        context = run_context(cfg)
        prepare_proposal(detector.proposal, bench, context)  # a proposal network (detector) loads here
        detector.feature.prepare(bench, context)
        detector.feature.to(context.device)
        return cls(detector, bench)

    @property
    def num_images(self) -> int:
        return self.detector.index.num_images

    def add(self, image: Tensor | np.ndarray, meta: Any = None) -> int:
        """Encode ``image`` (proposals + features) into the map; its new id."""
        _, feats = self.detector.encode(as_frame(image))  # any part count: the map becomes ragged
        return self._add_feats(feats, meta)

    def _add_feats(self, feats: Tensor, meta: Any) -> int:
        new_id = self._next_id
        self.detector.index.add(FeatureDatabase(torch.tensor([new_id]), feats[None].cpu()))
        self.meta[new_id], self._next_id = meta, new_id + 1
        return new_id

    def query(self, image: Tensor | np.ndarray, k: int | None = None) -> Result:
        """The ``k`` (default: the config's ``n_hypotheses``) best map images and the LoC map."""
        image, k = as_frame(image), _check_k(k)
        if self.num_images == 0:
            return Result(torch.empty(0, dtype=torch.long), torch.empty(0), None)
        pred = self.detector.locate(image, n_hypotheses=k)
        return Result(pred.hypothesis_ids, pred.hypothesis_scores, pred.loc, pred.timings)

    def query_and_add(self, image: Tensor | np.ndarray, meta: Any = None, k: int | None = None) -> Result:
        """``query`` against the map so far, then ``add`` the image (one feature extraction)."""
        image = as_frame(image)  # refused before the query, not between query and add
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
            data: dict[str, Tensor] = {}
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
                # what load verifies before it uses the features (as the cache's manifests, §9)
                "shapes": {k: list(v.shape) for k, v in data.items()},
                "files": file_records(tmp),
            }
            (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True))
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return publish(tmp, folder, None)

    @classmethod
    def load(cls, folder: str | Path, overrides: Sequence[str] | SLAMMap = ()) -> SLAMMap:
        """The map saved in ``folder``, searched with the config ``overrides`` (or an existing map's
        detector). The save is verified before the detector is built (:func:`read_saved_map`); a map
        saved with another feature or proposal config, or of another feature dimension, is refused."""
        folder = Path(folder)
        manifest, payload = read_saved_map(folder)
        target = overrides if isinstance(overrides, SLAMMap) else cls.from_config(overrides)
        here = json.loads(json.dumps(target._fingerprints()))
        for key in ("feature", "proposal"):
            if manifest[key] != here[key]:
                raise ConfigError(
                    f"{folder}: the map was built with {key} {manifest[key]}, this config has {here[key]}; "
                    f"load it with the config it was built with, or rebuild the map"
                )
        dim = getattr(target.detector.feature, "dim", None)
        if payload is not None and isinstance(dim, int) and payload["feats"].shape[-1] != dim:
            raise MapError(
                f"{folder / FEATURES}: features of dimension {payload['feats'].shape[-1]}, this map's "
                f"feature extractor gives {dim}"
            )
        slam = cls(target.detector, target.benchmark)
        slam.detector.index.database = None
        if payload is not None:
            slam.detector.index.build(FeatureDatabase(payload["ids"], payload["feats"], payload.get("valid")))
        slam.meta = {int(k): v for k, v in manifest["meta"].items()}
        slam._next_id = int(manifest["next_id"])
        return slam


def _manifest(folder: Path) -> dict[str, Any]:
    path = folder / MANIFEST
    if not folder.is_dir():
        raise MapError(f"{folder}: no such folder (a map folder written by SLAMMap.save)")
    if not path.is_file():
        raise MapError(f"{path}: file missing ({folder} is not a saved map)")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise MapError(f"{path}: not UTF-8 text; the save is damaged") from None
    except json.JSONDecodeError as exc:
        raise MapError(f"{path}: not valid JSON ({exc.msg}, char {exc.pos}); the save is damaged") from None
    if not isinstance(manifest, dict):
        raise MapError(f"{path}: not a JSON object; the save is damaged")
    if manifest.get("format_version") != FORMAT_VERSION:
        raise ConfigError(
            f"{folder}: map format version {manifest.get('format_version')}, this package reads "
            f"{FORMAT_VERSION}: rebuild the map"
        )
    kinds = {"feature": dict, "proposal": dict, "num_images": int, "next_id": int, "meta": dict}
    for key, kind in kinds.items():
        value = manifest.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise MapError(f"{path}: field '{key}' is missing or not a {kind.__name__}; the save is damaged")
    if any(not k.isdigit() for k in manifest["meta"]):
        raise MapError(f"{path}: field 'meta' has a key that is not an image id; the save is damaged")
    if len(manifest["meta"]) != manifest["num_images"]:
        raise MapError(
            f"{path}: lists {len(manifest['meta'])} images in 'meta' but num_images is "
            f"{manifest['num_images']}; the save is damaged"
        )
    return manifest


def read_saved_map(folder: Path) -> tuple[dict[str, Any], dict[str, Tensor] | None]:
    """The manifest and the features (None for an empty map) of a saved map, verified.

    A save lists its files' sizes and sha256 (``files``) and its tensors' shapes (``shapes``); each is
    checked before the features are used, then the tensors against the manifest: ids (M,) int64, one
    per image of ``meta`` and below ``next_id``; feats (M, n, D) float; valid (M, n) bool. A save of an
    earlier version has no hashes: its tensors are checked the same way, with a warning that its bytes
    could not be verified (saving it again adds them). Refusals are :class:`MapError` naming the file.
    """
    manifest = _manifest(folder)
    files, n = manifest.get("files"), manifest["num_images"]
    if files is None:
        warnings.warn(
            f"{folder}: saved without file hashes (an earlier version); its shapes are checked, its bytes "
            "are not: save() it again to add them",
            stacklevel=3,
        )
    elif not isinstance(files, dict):
        raise MapError(f"{folder / MANIFEST}: field 'files' is not a JSON object; the save is damaged")
    elif files:
        reason = check_files(folder, files)
        if reason:
            raise MapError(f"{folder}: {reason}; the save is damaged")
    path = folder / FEATURES
    if not path.is_file():
        if n:
            raise MapError(f"{path}: file missing; the manifest lists {n} images")
        return manifest, None
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable file is the same damage
        raise MapError(f"{path}: cannot be read ({type(exc).__name__}); the save is damaged") from None
    _check_payload(path, payload, manifest)
    return manifest, payload


def _check_payload(path: Path, payload: Any, manifest: dict[str, Any]) -> None:
    if not isinstance(payload, dict) or set(payload) not in ({"ids", "feats"}, {"ids", "feats", "valid"}):
        raise MapError(f"{path}: expected a dict of ids, feats (and valid); the save is damaged")
    if not all(isinstance(v, Tensor) for v in payload.values()):
        raise MapError(f"{path}: ids, feats and valid must be tensors; the save is damaged")
    ids, feats, valid = payload["ids"], payload["feats"], payload.get("valid")
    shapes = manifest.get("shapes")
    if shapes is not None:
        got = {k: list(v.shape) for k, v in payload.items()}
        if got != shapes:
            raise MapError(f"{path}: tensor shapes {got}, the manifest records {shapes}")
    n = manifest["num_images"]
    if ids.dtype != torch.long or ids.shape != (n,):
        raise MapError(f"{path}: ids must be ({n},) int64 (num_images), got {tuple(ids.shape)} {ids.dtype}")
    if not feats.dtype.is_floating_point or feats.ndim != 3 or feats.shape[0] != n or 0 in feats.shape:
        raise MapError(f"{path}: feats must be ({n}, n, D) float, got {tuple(feats.shape)} {feats.dtype}")
    if valid is not None and (valid.dtype != torch.bool or valid.shape != feats.shape[:2]):
        raise MapError(
            f"{path}: valid must be {tuple(feats.shape[:2])} bool, got {tuple(valid.shape)} {valid.dtype}"
        )
    listed = sorted(int(k) for k in manifest["meta"])
    if sorted(ids.tolist()) != listed:
        raise MapError(f"{path}: its image ids differ from the manifest's 'meta' ids")
    if n and max(listed) >= manifest["next_id"]:
        raise MapError(f"{path}: image id {max(listed)} is not below the manifest's next_id")
