"""``proposal_net`` as the model cache trains it: the train images' object boxes (format 1.2), or
where a benchmark has none, its train pairs' change boxes (1.3); one fit."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar

import lightning as L
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch.utils.data import DataLoader, Dataset

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.datamodule import split_train_val
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.torchvision_backbone import read_state_dict
from lcdicd_zoo.markers import Batch, Checkpoint, Epochs, Fraction
from lcdicd_zoo.models.exported import WEIGHTS, StateDictNetwork
from lcdicd_zoo.models.proposal_net.lightning_model import ProposalNet
from lcdicd_zoo.models.proposal_net.torch_model import OUTPUT_STRIDE, ObjectnessNet
from lcdicd_zoo.training import fit

log = logging.getLogger(__name__)


def targets(boxes: np.ndarray, out_hw: tuple[int, int]) -> dict[str, torch.Tensor]:
    """CenterNet targets of (n, 4) XYXY boxes given in output cells on an ``out_hw`` grid: ``heat``
    (h, w) the max over boxes of a Gaussian at each centre (sigma = side / 6 per axis, 1 at the
    centre cell), ``size`` (2, h, w) log width / height and ``offset`` (2, h, w) at the centre cells,
    ``centre`` (h, w) bool."""
    h, w = out_hw
    heat = np.zeros((h, w), np.float32)
    size = np.zeros((2, h, w), np.float32)
    offset = np.zeros((2, h, w), np.float32)
    centre = np.zeros((h, w), bool)
    ys, xs = np.arange(h, dtype=np.float32)[:, None] + 0.5, np.arange(w, dtype=np.float32)[None] + 0.5
    # larger boxes first, so a small box's centre wins a shared cell (it is the harder one to find)
    for x0, y0, x1, y1 in sorted(boxes.tolist(), key=lambda b: -(b[2] - b[0]) * (b[3] - b[1])):
        bw, bh = max(x1 - x0, 1e-3), max(y1 - y0, 1e-3)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        i, j = min(max(int(cy), 0), h - 1), min(max(int(cx), 0), w - 1)
        sx, sy = max(bw / 6, 0.5), max(bh / 6, 0.5)
        g = np.exp(-(((xs - (j + 0.5)) ** 2) / (2 * sx**2) + ((ys - (i + 0.5)) ** 2) / (2 * sy**2)))
        heat = np.maximum(heat, g.astype(np.float32))
        heat[i, j] = 1.0
        size[:, i, j] = (np.log(bw), np.log(bh))
        offset[:, i, j] = (cx - j, cy - i)
        centre[i, j] = True
    return {
        "heat": torch.from_numpy(heat),
        "size": torch.from_numpy(size),
        "offset": torch.from_numpy(offset),
        "centre": torch.from_numpy(centre),
    }


class BoxDataset(Dataset):
    """Train images at ``input_size`` with their object boxes' targets; ``flip``: each sample is
    mirrored left-right with probability 1/2 (the global torch RNG: seeded, and saved on resume)."""

    def __init__(self, images: torch.Tensor, boxes: Sequence[np.ndarray], flip: bool) -> None:
        self.images, self.boxes, self.flip = images, list(boxes), bool(flip)

    def __len__(self) -> int:
        return len(self.images)

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        image, boxes = self.images[index], self.boxes[index].copy()  # boxes in input pixels
        h, w = image.shape[-2:]
        if self.flip and bool(torch.rand(()) < 0.5):
            image = image.flip(-1)
            boxes[:, [0, 2]] = w - boxes[:, [2, 0]]
        return {"image": image, **targets(boxes / OUTPUT_STRIDE, (h // OUTPUT_STRIDE, w // OUTPUT_STRIDE))}


#: where a train pair's change is an object: on its query (t1) unless it disappeared from it (then on
#: its reference, t0); ``changed`` (kind unknown, e.g. a binary mask's component) counts as the query's
OBJECT_ON_REFERENCE = ("disappeared",)


def pair_object_boxes(bench: Benchmark) -> dict[int, list[tuple[float, float, float, float]]]:
    """Object boxes (XYXY, the image's pixels) of every train image in a train pair, from the pairs'
    changes: appeared, replaced and changed boxes are objects of the pair's query, a disappeared
    object's box one of its reference (the two images have one size, so the box carries over). An
    image in several pairs gets each distinct box once; one in pairs without change gets none."""
    out: dict[int, set[tuple[float, float, float, float]]] = {}
    for tp in bench.train_pairs:
        out.setdefault(tp.query_id, set())
        out.setdefault(tp.reference_id, set())
        for a in tp.changes:
            out[tp.reference_id if a.change in OBJECT_ON_REFERENCE else tp.query_id].add(a.xyxy)
    return {iid: sorted(boxes) for iid, boxes in sorted(out.items())}


def box_source(bench: Benchmark) -> str:
    """``object_boxes`` (the train images' own, 1.2) where the benchmark has them, else ``train_pairs``
    (1.3: their change boxes); a benchmark with neither is refused."""
    if bench.object_annotations:
        return "object_boxes"
    if bench.train_pairs:
        return "train_pairs"
    raise UserError(
        f"{bench.root}: no object boxes on train images (format 1.2, change null) and no train pairs (1.3) "
        "to train proposal_net on; the synthetic benchmarks have both, a converted one has train pairs "
        "where its dataset has a train split with change masks"
    )


def train_boxes(bench: Benchmark, input_size: tuple[int, int]) -> tuple[torch.Tensor, list[np.ndarray], str]:
    """The training images at ``input_size`` (N, 3, H, W), their object boxes scaled to it (XYXY) and
    the boxes' source (:func:`box_source`): every train image with its object boxes, or every train
    image in a train pair with :func:`pair_object_boxes` (a train image in no pair has no label)."""
    source = box_source(bench)
    if source == "object_boxes":
        records = sorted(bench.by_role("train"), key=lambda r: r.id)
        by_image = {rec.id: [a.xyxy for a in bench.annotations_of(rec.id)] for rec in records}
    else:
        by_image = pair_object_boxes(bench)
        records = [bench.image(iid) for iid in by_image]
    h, w = input_size
    images, boxes = [], []
    for rec in records:
        images.append(to_tensor(bench.load_image(rec), input_size))
        scale = np.array([w / rec.width, h / rec.height] * 2, np.float32)
        boxes.append(np.array(by_image[rec.id], np.float32).reshape(-1, 4) * scale)
    return torch.stack(images), boxes, source


class ProposalNetTrainable(StateDictNetwork):
    """``conf/model/proposal_net.yaml``: a :class:`ProposalNet` module config and its training budget.

    ``module`` stays a config (``_recursive_: false``) so every fit builds a fresh, seeded network.
    The key is the module config, ``max_epochs``, ``batch_size``, ``val_fraction`` and ``flip``.
    """

    #: what it learns from, in a leaderboard row that cannot run it (``check_data`` decides)
    learns_from: ClassVar[str] = "train object boxes or train pairs"

    def __init__(
        self,
        name: str,
        module: DictConfig,  # a ProposalNet config, built when it trains
        max_epochs: Epochs,
        batch_size: Batch,
        val_fraction: Fraction,
        flip: bool = True,
        checkpoint: Checkpoint = None,
    ) -> None:
        self.name, self.module = name, module
        self.max_epochs, self.batch_size = int(max_epochs), int(batch_size)
        self.val_fraction, self.flip, self.checkpoint = float(val_fraction), bool(flip), checkpoint
        self.net_config = to_plain(module["net"])
        self.input_size = (int(self.net_config["input_size"][0]), int(self.net_config["input_size"][1]))

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        return {
            "module": to_plain(self.module),
            "max_epochs": self.max_epochs,
            "batch_size": self.batch_size,
            "val_fraction": self.val_fraction,
            "flip": self.flip,
        }

    def build_net(self) -> ObjectnessNet:
        """A fresh network of this config (random initialisation: load weights into it)."""
        return instantiate(self.module["net"])

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        L.seed_everything(context.seed, workers=True)
        images, boxes, source = train_boxes(bench, self.input_size)
        what = (
            "the train images' object boxes" if source == "object_boxes" else "the train pairs' change boxes"
        )
        log.info(
            "%s: learns from %s (%d boxes on %d images)", self.name, what, sum(map(len, boxes)), len(boxes)
        )
        train_idx, val_idx = split_train_val(len(images), self.val_fraction, context.seed)
        module: ProposalNet = instantiate(self.module)
        gen = torch.Generator().manual_seed(int(context.seed))
        train = DataLoader(
            BoxDataset(images[train_idx], [boxes[i] for i in train_idx], self.flip),
            batch_size=self.batch_size, shuffle=True, generator=gen,
        )  # fmt: skip
        val = None
        if val_idx:
            val = DataLoader(BoxDataset(images[val_idx], [boxes[i] for i in val_idx], False), self.batch_size)
        trainer, seconds = fit(
            module, train, val, context.trainer, run_dir, self.max_epochs, checkpoint_dir=checkpoints
        )
        if context.trainer.get("fast_dev_run") or not trainer.is_global_zero:
            return None
        torch.save({"state_dict": module.net.cpu().state_dict(), "net": self.net_config}, out / WEIGHTS)
        log.info("%s: trained in %.1f s", self.name, seconds)
        return {
            "weights": WEIGHTS,
            "train_images": len(train_idx),
            "val_images": len(val_idx),
            "train_boxes": int(sum(len(boxes[i]) for i in train_idx)),
            "box_source": source,
            "fit_seconds": seconds,
            "final_metrics": {k: float(v) for k, v in trainer.callback_metrics.items()},
        }

    def check_data(self, bench: Benchmark) -> None:
        """Object boxes or train pairs to learn from (:func:`box_source`), else a UserError."""
        box_source(bench)

    def load_file(self, path: Path, what: str) -> ObjectnessNet:
        """A network of this config with the state dict in ``path`` (``{"state_dict": ...}`` or bare)."""
        payload = read_state_dict(path, what)
        net = self.build_net()
        try:
            net.load_state_dict(payload, strict=True)
        except RuntimeError as exc:
            raise UserError(f"{what}: does not fit {self.name}.module.net: {str(exc)[:300]}") from None
        return net.eval()
