"""A siamese change network as the model cache trains it: the benchmark's train pairs, one seeded fit."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any

import cv2
import lightning as L
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch.utils.data import DataLoader, WeightedRandomSampler

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.export import ExportSamples, OnnxGraph
from lcdicd_zoo.features.torchvision_backbone import read_state_dict
from lcdicd_zoo.markers import MAX_SIDE, Batch, Checkpoint, Epochs, Fraction, Len, Limit, Min, NonNegativeInt
from lcdicd_zoo.models.exported import WEIGHTS, StateDictNetwork
from lcdicd_zoo.models.siamese.data import ChangePairs, PairAugment, pair_weights
from lcdicd_zoo.models.siamese.lightning_model import SiameseModule
from lcdicd_zoo.models.siamese.torch_model import PairGraph, change_probability, weights_path
from lcdicd_zoo.store.digest import file_digest
from lcdicd_zoo.training import fit

log = logging.getLogger(__name__)


def require_train_pairs(bench: Benchmark, name: str) -> None:
    """One line saying what the data lacks and how to add it, before any work."""
    if not bench.train_pairs:
        raise UserError(
            f"{bench.root}: no train pairs (format 1.3 'train_pairs': two train images and their changes) "
            f"for {name} to learn from; the synthetic benchmarks write them "
            "(data.generator.train_pairs_per_place), `convert` writes a dataset's train split as train pairs"
        )


class SiameseTrainable(StateDictNetwork):
    """``conf/model/<fc_siam_diff|fc_siam_conc|siam_resnet>.yaml``: a :class:`SiameseModule` config,
    the size pairs are trained and predicted at, the augmentation, the sampling and the budget.

    ``module`` stays a config (``_recursive_: false``) so every fit builds a fresh, seeded network.
    Each epoch draws ``len(train pairs)`` pairs with replacement (:func:`~.data.pair_weights`: the pairs
    without change make ``no_change_share`` of them). The cache key is the module config (and the
    digest of a local backbone file), ``input_size``, ``augment``, ``no_change_share``, ``max_epochs``
    and ``batch_size``; ``num_workers`` does not change the weights (seeded workers).
    """

    def __init__(
        self,
        name: str,
        module: DictConfig,  # a SiameseModule config
        input_size: Annotated[Sequence[Annotated[int, Min(16), Limit(MAX_SIDE)]], Len(2, 2)],
        max_epochs: Epochs,
        batch_size: Batch,
        augment: PairAugment | None = None,  # its keys, as a config node
        no_change_share: Fraction = 0.25,
        num_workers: NonNegativeInt = 0,
        checkpoint: Checkpoint = None,
    ) -> None:
        self.name, self.module = name, module
        self.input_size = (int(input_size[0]), int(input_size[1]))
        if min(self.input_size) < 16:
            raise ValueError(f"input_size must be at least 16 x 16, got {list(self.input_size)}")
        if not 0.0 <= float(no_change_share) < 1.0:
            raise ValueError(f"no_change_share must be in [0, 1), got {no_change_share}")
        self.max_epochs, self.batch_size = int(max_epochs), int(batch_size)
        self.augment = PairAugment(**dict(augment)) if augment is not None else None
        self.no_change_share, self.num_workers = float(no_change_share), int(num_workers)
        self.checkpoint = checkpoint

    def check_data(self, bench: Benchmark) -> None:
        """Refuse a benchmark without train pairs before any work (``train`` calls it first)."""
        require_train_pairs(bench, self.name)

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        backbone = weights_path(str(self.module["net"].get("weights", "random")))
        return {
            "module": to_plain(self.module),
            "backbone_digest": file_digest(backbone) if backbone is not None and backbone.is_file() else None,
            "input_size": list(self.input_size),
            "augment": None if self.augment is None else vars(self.augment),
            "no_change_share": self.no_change_share,
            "max_epochs": self.max_epochs,
            "batch_size": self.batch_size,
        }

    def build_net(self, for_loading: bool = False) -> torch.nn.Module:
        """A fresh network of this config; ``for_loading``: its backbone left random (the trained file
        holds every weight, so loading one reads no backbone file and downloads nothing)."""
        net = self.module["net"]
        if for_loading and "weights" in net:
            return instantiate(net, weights="random")
        return instantiate(net)

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        require_train_pairs(bench, self.name)
        L.seed_everything(context.seed, workers=True)
        data = ChangePairs(bench, self.input_size, self.augment)
        gen = torch.Generator().manual_seed(int(context.seed))
        sampler = WeightedRandomSampler(
            pair_weights(data.has_change(), self.no_change_share), len(data), replacement=True, generator=gen
        )
        loader = DataLoader(
            data, batch_size=self.batch_size, sampler=sampler, num_workers=self.num_workers, generator=gen
        )
        module: SiameseModule = instantiate(self.module)
        trainer, seconds = fit(
            module, loader, None, context.trainer, run_dir, self.max_epochs, checkpoint_dir=checkpoints
        )
        if context.trainer.get("fast_dev_run") or not trainer.is_global_zero:
            return None
        torch.save(
            {"state_dict": module.net.cpu().state_dict(), "net": to_plain(self.module["net"])}, out / WEIGHTS
        )
        log.info("%s: trained in %.1f s on %d train pairs", self.name, seconds, len(data))
        return {
            "weights": WEIGHTS,
            "train_pairs": len(data),
            "pairs_without_change": int((~data.has_change()).sum()),
            "fit_seconds": seconds,
            "final_metrics": {k: float(v) for k, v in trainer.callback_metrics.items()},
        }

    def load_file(self, path: Path, what: str) -> torch.nn.Module:
        """A network of this config with the state dict in ``path``; another architecture's or shape's
        file is a one-line error naming it."""
        payload = read_state_dict(path, what)  # weights_only: no code is unpickled
        net = self.build_net(for_loading=True)
        try:
            net.load_state_dict(payload, strict=True)
        except RuntimeError as exc:
            raise UserError(f"{what}: does not fit {self.name}.module.net: {str(exc)[:300]}") from None
        return net.eval()

    def onnx_graphs(self, folder: Path, samples: ExportSamples) -> list[OnnxGraph]:
        """``<name>_pair.onnx``: the change probability of a query against a reference, both RGB uint8.

        Checked on real benchmark images: each sample query against the previous sample (resized to its
        size; a numerical check of the graph, not a meaningful pair)."""
        net = self.load(folder)
        graph = PairGraph(net, self.input_size).eval()
        images = [np.ascontiguousarray(im) for im in samples.images]
        pairs = []
        for i, query in enumerate(images):
            other = images[i - 1] if len(images) > 1 else query[:, ::-1]
            reference = cv2.resize(
                np.ascontiguousarray(other), (query.shape[1], query.shape[0]), interpolation=cv2.INTER_AREA
            )
            pairs.append((torch.from_numpy(reference), torch.from_numpy(query)))

        def reference(ref: torch.Tensor, qry: torch.Tensor) -> list[torch.Tensor]:
            # eval's path: images decoded by to_tensor, the detector's change_probability
            r, q = (to_tensor(x.numpy())[None] for x in (ref, qry))
            return [change_probability(net, r, q, self.input_size)[0, 0]]

        h, w = self.input_size
        return [
            OnnxGraph(
                name=f"{self.name}_pair",
                module=graph,
                input_names=("reference", "query"),
                output_names=("change_probability",),
                samples=pairs,
                reference=reference,
                description=(
                    "reference, query: RGB uint8 (H, W, 3) of one size -> change_probability (H, W) float in "
                    f"[0, 1], in the query's pixels: /255, both resized to {h} x {w} (bilinear), "
                    f"{type(net).__name__} logits resized back (bilinear), sigmoid"
                ),
                dynamic_axes={
                    "reference": {0: "height", 1: "width"},
                    "query": {0: "height", 1: "width"},
                    "change_probability": {0: "height", 1: "width"},
                },
            )
        ]
