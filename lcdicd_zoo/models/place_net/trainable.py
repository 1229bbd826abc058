"""The place feature as the model cache trains it: the train role's proposal crops, one seeded fit."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Annotated, Any, ClassVar

import lightning as L
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch.utils.data import DataLoader

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.markers import MAX_BATCH, Checkpoint, Epochs, Limit, Min, NonNegativeInt
from lcdicd_zoo.models.exported import WEIGHTS, FeatureNetwork, load_network_file
from lcdicd_zoo.models.place_net.crops import Augment, PlaceCrops, collate_classes, place_groups
from lcdicd_zoo.models.place_net.lightning_model import PlaceNetModule
from lcdicd_zoo.models.place_net.torch_model import PlaceNet
from lcdicd_zoo.proposals import prepare_proposal
from lcdicd_zoo.store.keys import key_config
from lcdicd_zoo.training import fit

log = logging.getLogger(__name__)


class PlaceNetTrainable(FeatureNetwork):
    """``conf/model/place_net.yaml``: a :class:`PlaceNetModule` config, the proposal whose crops it
    learns from, the augmentation and the budget.

    Each batch holds ``batch_classes`` (place, box) classes with every session of each
    (:class:`~lcdicd_zoo.models.place_net.crops.PlaceCrops`), so every anchor has its positives in
    the batch. The cache key is the module config, the proposal config, ``augment``, ``max_epochs``
    and ``batch_classes``; ``num_workers`` does not change the weights (seeded workers).
    """

    #: what it learns from, in a leaderboard row that cannot run it (``check_data`` decides)
    learns_from: ClassVar[str] = "train images of a place seen twice, or train pairs"

    network = PlaceNet
    graph_name = "place_net_feature"  # ``feature=place_net`` from a decoded image and its boxes
    graph_steps = "PlaceNet (conv stages, pooling, linear), L2-normalised"

    def __init__(
        self,
        name: str,
        module: DictConfig,  # a PlaceNetModule config, built when it trains
        proposal: DictConfig,  # the boxes it learns from (the run's proposal config)
        max_epochs: Epochs,
        batch_classes: Annotated[int, Min(2), Limit(MAX_BATCH)],
        augment: Augment | None = None,  # its keys, as a config node
        num_workers: NonNegativeInt = 0,
        checkpoint: Checkpoint = None,
    ) -> None:
        self.name, self.module, self.proposal = name, module, proposal
        self.max_epochs, self.batch_classes = int(max_epochs), int(batch_classes)
        self.augment = Augment(**dict(augment)) if augment is not None else None
        self.num_workers, self.checkpoint = int(num_workers), checkpoint
        net = module["net"]
        self.input_size = (int(net["input_size"][0]), int(net["input_size"][1]))
        self.feature_dim = int(net["dim"])

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        return {
            "module": to_plain(self.module),
            "proposal": key_config(to_plain(self.proposal)),  # a moved proposal keeps its key
            "augment": None if self.augment is None else vars(self.augment),
            "max_epochs": self.max_epochs,
            "batch_classes": self.batch_classes,
        }

    def check_data(self, bench: Benchmark) -> None:
        """Refuse, before any work, a benchmark whose train images give no positives
        (:func:`~lcdicd_zoo.models.place_net.crops.place_groups`)."""
        place_groups(bench)

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        L.seed_everything(context.seed, workers=True)
        proposal = instantiate(self.proposal)
        prepare_proposal(proposal, bench, context)  # detector: its network loaded or trained first
        data = PlaceCrops(bench, proposal, self.input_size, self.augment)
        what = "the train images' places" if data.source == "places" else "the train pairs (one place each)"
        log.info(
            "%s: learns from %s (%d images, %d places)", self.name, what, len(data.images), len(data.members)
        )
        loader = DataLoader(
            data,
            batch_size=self.batch_classes,
            shuffle=True,
            collate_fn=collate_classes,
            num_workers=self.num_workers,
            generator=torch.Generator().manual_seed(int(context.seed)),
        )
        module: PlaceNetModule = instantiate(self.module)
        trainer, seconds = fit(
            module, loader, None, context.trainer, run_dir, self.max_epochs, checkpoint_dir=checkpoints
        )
        if context.trainer.get("fast_dev_run") or not trainer.is_global_zero:
            return None
        export_weights(module.net.cpu().eval(), out / WEIGHTS)
        log.info("%s: trained in %.1f s", self.name, seconds)
        return {
            "weights": WEIGHTS,
            "feature_dim": module.net.dim,
            "train_images": len(data.images),
            "classes": len(data),
            "place_source": data.source,
            "fit_seconds": seconds,
            "final_metrics": {k: float(v) for k, v in trainer.callback_metrics.items()},
        }


def export_weights(net: PlaceNet, path: Path) -> Path:
    """Save ``net`` (state dict + ``net.init_args``); :func:`load_network` reads it with ``weights_only``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"network": net.init_args, "state_dict": net.state_dict()}, path)
    return path


def load_network(path: Path, map_location: str = "cpu") -> PlaceNet:
    """The :class:`PlaceNet` saved by :func:`export_weights`, in eval mode (no code is unpickled)."""
    return load_network_file(PlaceNet, path, map_location)
