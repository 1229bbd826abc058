"""The AE baseline as the model cache trains it: k-means over the map's references, one AE per cluster.

A cluster with fewer images than ``batch_size`` trains on one smaller batch per epoch (every image is
seen once per epoch); the number of optimiser steps per epoch is ceil(n / batch_size). The budget
(``budget.kind``) is epochs per cluster (so a small cluster gets fewer steps), optimiser steps per
cluster (the same for every k), or until the training loss settles (:mod:`lcdicd_zoo.training.budget`).
"""

from __future__ import annotations

import logging
import typing
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import lightning as L
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from torch.utils.data import DataLoader, Dataset
from tqdm.auto import tqdm

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.datamodule import collate_samples
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.export import ExportSamples, OnnxGraph, ReconstructionErrorGraph
from lcdicd_zoo.markers import MAX_CLUSTERS, Batch, Checkpoint, Limit, Min, NonNegativeInt
from lcdicd_zoo.models.ae_baseline.clustering import (
    DESCRIPTORS,
    Descriptor,
    KMeansSettings,
    describe,
    fit_kmeans,
    session_groups,
)
from lcdicd_zoo.models.ae_baseline.torch_model import ClusteredAutoencoders
from lcdicd_zoo.models.generic_ae.lightning_model import GenericAE
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder
from lcdicd_zoo.models.generic_ae.trainable import WEIGHTS, GenericAETrainable
from lcdicd_zoo.models.generic_ae.weights import export_weights, load_network
from lcdicd_zoo.store import read_manifest
from lcdicd_zoo.store.keys import config_key
from lcdicd_zoo.training import cache_entry, find_or_fit, fit
from lcdicd_zoo.training.budget import Budget
from lcdicd_zoo.training.cached_fit import check_given

log = logging.getLogger(__name__)


class TensorImages(Dataset):
    """Images held in memory as one (n, 3, h, w) tensor, served as :class:`ImageDataset` serves them.

    The AE baseline decodes every map image once (k-means needs them all anyway) and trains every
    cluster AE from this tensor: item ``i`` is ``{"image": images[i]}``, the same tensor
    :class:`ImageDataset` gives (``to_tensor`` at the AE's input size), so a DataLoader over it draws
    the same shuffles and batches and the weights are bit-identical to a loader over the files.
    """

    def __init__(self, images: torch.Tensor) -> None:
        self.images = images

    @classmethod
    def load(cls, bench: Benchmark, ids: list[int], size: tuple[int, int]) -> TensorImages:
        return cls.of([bench.load_image(i) for i in ids], size)

    @classmethod
    def of(cls, rgbs: list[np.ndarray], size: tuple[int, int]) -> TensorImages:
        return cls(torch.stack([to_tensor(im, size) for im in rgbs]))

    def subset(self, rows: list[int]) -> TensorImages:
        return TensorImages(self.images[rows])

    def __len__(self) -> int:
        return len(self.images)

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        return {"image": self.images[index]}


Init = Literal["scratch", "shared", "generic_ae"]
INITS = typing.get_args(Init)


class AEBaselineTrainable:
    """``conf/model/ae_baseline.yaml``: the clustering, each cluster AE's module config and budget.

    ``module`` (a :class:`GenericAE` config) is built fresh for every cluster; ``generic_ae`` (the
    generic AE's model config) is built only for ``descriptor.kind=generic_ae``. Both stay configs
    (``_recursive_: false``). ``budget`` is each cluster AE's (:class:`~lcdicd_zoo.training.budget.Budget`:
    epochs, steps or converge); the LR schedule's ``T_max`` is set from it. ``init=scratch`` (the
    paper) starts each cluster AE from a fresh seeded network; ``init=shared`` from the weights of one AE
    fit on every map reference with ``shared_budget`` (:class:`SharedAETrainable`, its own cache entry,
    so every k and variant on the same map shares it); ``init=generic_ae`` from the generic AE (fit on
    the train role, the one LCD-ICD's features come from: no extra fit when both run). Both are
    deviations from the paper. The cache key is every setting here but ``num_workers``,
    ``inner_progress`` and ``checkpoint``, plus the generic AE's own key when it describes the images or
    is the start, and the shared AE's key with ``init=shared``.
    """

    #: it learns the evaluated map's own references, so ``eval train_data=`` (a part trained on another
    #: benchmark) does not apply to it
    learns_the_map: ClassVar[bool] = True

    def __init__(
        self,
        name: str,
        k: Annotated[int, Min(1), Limit(MAX_CLUSTERS)],
        variant: Literal["generic", "season_specific"],
        descriptor: Descriptor,
        kmeans: KMeansSettings,
        module: DictConfig,  # a GenericAE config, built per cluster
        budget: Budget,  # its keys, as a config node
        batch_size: Batch,
        init: Init = "scratch",
        shared_budget: Budget | None = None,
        generic_ae: DictConfig | None = None,  # the generic AE's model config
        num_workers: NonNegativeInt = 0,
        inner_progress: bool = False,
        checkpoint: Checkpoint = None,
    ) -> None:
        self.name, self.k, self.variant = name, int(k), str(variant)
        self.descriptor, self.kmeans = to_plain(descriptor), to_plain(kmeans)
        if self.descriptor["kind"] not in DESCRIPTORS:
            raise ConfigError(
                f"{name}.descriptor.kind must be one of {DESCRIPTORS}, got {self.descriptor['kind']!r}"
            )
        if init not in INITS:
            raise ConfigError(f"{name}.init must be one of {INITS}, got {init!r}")
        self.module, self.generic_ae_cfg = module, generic_ae
        self.budget = Budget.of(to_plain(budget), f"{name}.budget")
        self.init = str(init)
        self.shared_budget = Budget.of(to_plain(shared_budget or {}), f"{name}.shared_budget")
        self.batch_size = int(batch_size)
        self.max_epochs = self.budget.max_epochs(1)  # what `train` checks the trainer keys with
        self.num_workers, self.inner_progress, self.checkpoint = (
            int(num_workers),
            bool(inner_progress),
            checkpoint,
        )
        self.input_size = tuple(int(s) for s in module["net"]["input_size"])

    # ------------------------------------------------------------------ the descriptor's generic AE
    def descriptor_model(self) -> GenericAETrainable | None:
        if self.descriptor["kind"] != "generic_ae":
            return None
        return self.generic_model(f"{self.name}.descriptor.kind=generic_ae")

    def generic_model(self, why: str) -> GenericAETrainable:
        """The generic AE's trainable (built from ``generic_ae``), for the descriptor or the start."""
        if self.generic_ae_cfg is None:
            raise ConfigError(f"{why} needs {self.name}.generic_ae (a model config)")
        return instantiate(self.generic_ae_cfg)

    def start_model(self) -> GenericAETrainable | None:
        """init=generic_ae: the generic AE every cluster AE starts from; its network must be the cluster
        AE's (the same ``net`` config), else the weights could not be loaded."""
        if self.init != "generic_ae":
            return None
        model = self.generic_model(f"{self.name}.init=generic_ae")
        ours, theirs = to_plain(self.module["net"]), to_plain(self.generic_ae_cfg["module"]["net"])
        if ours != theirs:
            raise ConfigError(
                f"{self.name}.init=generic_ae needs the cluster AE's network to be the generic AE's: "
                f"{self.name}.module.net is {ours}, generic_ae.module.net is {theirs}"
            )
        return model

    def descriptor_net(self, bench: Benchmark, context: RunContext) -> ConvAutoencoder | None:
        """The generic AE that describes images for k-means (found or trained), or None (thumbnails)."""
        model = self.descriptor_model()
        return model.load(find_or_fit(model, bench, context)) if model is not None else None

    def shared_model(self) -> SharedAETrainable | None:
        return SharedAETrainable(self) if self.init == "shared" else None

    # ------------------------------------------------------------------ one AE's fit
    def module_config(self, budget: Budget) -> DictConfig:
        """``module`` with its schedule following ``budget``: ``T_max`` = its horizon, stepped per epoch
        (kind=epochs) or per optimiser step (steps, converge)."""
        cfg = OmegaConf.create(to_plain(self.module))
        if cfg.get("scheduler") is not None and "T_max" in cfg.scheduler:
            cfg.scheduler.T_max = budget.horizon
        cfg.scheduler_interval = budget.interval
        return cfg

    def fit_one(
        self,
        images: TensorImages,
        budget: Budget,
        context: RunContext,
        run_dir: Path,
        checkpoint_dir: Path,
        start: dict[str, torch.Tensor] | None = None,
    ) -> tuple[GenericAE, L.Trainer, float]:
        """One AE on ``images`` (seeded by the caller) for ``budget``, from ``start`` (a state dict) or a
        fresh network. The lean Trainer: no logger, ``resume.ckpt`` only (docs/architecture.md §4)."""
        loader = DataLoader(
            images,
            batch_size=self.batch_size,
            shuffle=True,
            collate_fn=collate_samples,
            num_workers=self.num_workers,
        )
        module: GenericAE = instantiate(self.module_config(budget))
        if start is not None:
            module.net.load_state_dict(start)
        trainer, seconds = fit(
            module, loader, None, context.trainer, run_dir, budget.max_epochs(len(loader)),
            progress=self.inner_progress, checkpoint_dir=checkpoint_dir, lean=True,
            callbacks=budget.callbacks(),
        )  # fmt: skip
        return module, trainer, seconds

    # ------------------------------------------------------------------ Trainable
    @staticmethod
    def model_key(model: GenericAETrainable | None, bench: Benchmark, context: RunContext) -> str | None:
        """What identifies a generic AE the baseline depends on: None without one, a given checkpoint's
        file hashes (or its folder, if none recorded), else its own cache key (a change of its config
        retrains the baseline)."""
        if model is None:
            return None
        if model.checkpoint:
            folder = Path(model.checkpoint).expanduser()
            files = check_given(folder, f"{model.name}.checkpoint").get("files")
            return config_key(files) if files else str(folder)
        return cache_entry(model, bench, context).key

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        desc_key = self.model_key(self.descriptor_model(), bench, context)
        shared = self.shared_model()
        start = self.start_model()
        return {
            "k": self.k,
            "variant": self.variant,
            "descriptor": self.descriptor,
            "descriptor_model": desc_key,
            "kmeans": self.kmeans,
            "module": to_plain(self.module),
            "budget": self.budget.key(),
            "init": self.init,
            "shared_model": None if shared is None else cache_entry(shared, bench, context).key,
            **({"start_model": self.model_key(start, bench, context)} if start is not None else {}),
            "batch_size": self.batch_size,
        }

    def shared_start(self, bench: Benchmark, context: RunContext) -> dict[str, torch.Tensor] | None:
        """The weights every cluster AE starts from (found or trained): the shared AE's (init=shared),
        the generic AE's (init=generic_ae); None with init=scratch."""
        shared, start = self.shared_model(), self.start_model()
        if shared is None and start is None:
            return None
        if context.trainer.get("fast_dev_run"):  # a smoke test trains no usable shared AE
            log.info("%s: trainer.fast_dev_run: cluster AEs start from scratch", self.name)
            return None
        if start is not None:
            return start.load(find_or_fit(start, bench, context)).state_dict()
        return load_network(find_or_fit(shared, bench, context) / WEIGHTS).state_dict()

    def map_groups(self, bench: Benchmark) -> dict[str, list[int]]:
        """The map image ids of each training group, refused when a group has fewer images than ``k``
        clusters: checked before anything trains (the generic AE, the shared AE) or is locked."""
        groups = session_groups(bench, self.variant)
        if not groups:
            raise UserError(f"{bench.root}: the benchmark has no map images to train the AE baseline on")
        for name, ids in groups.items():
            if len(ids) < self.k:
                raise ConfigError(
                    f"{self.name}.k={self.k} clusters but only {len(ids)} map ({name}) images to cluster; "
                    f"lower {self.name}.k"
                )
        return groups

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        groups = self.map_groups(bench)
        net = self.descriptor_net(bench, context)  # may train the generic AE first (seeding itself)
        start = self.shared_start(bench, context)  # may train the shared AE first (seeding itself)
        L.seed_everything(context.seed, workers=True)
        manifest_groups, jobs, offset = [], [], 0
        for name, ids in groups.items():
            rgbs = [bench.load_image(i) for i in ids]  # decoded once: k-means and every cluster's AE
            desc = describe(rgbs, self.descriptor["kind"], self.descriptor["size"], net)
            images = TensorImages.of(rgbs, self.input_size)
            del rgbs
            labels, centroids = fit_kmeans(
                desc,
                self.k,
                context.seed,
                int(self.kmeans["n_init"]),
                int(self.kmeans["max_iter"]),
                what=f"map ({name})",
            )
            manifest_groups.append(
                {
                    "name": name,
                    "offset": offset,
                    "centroids": centroids.tolist(),
                    "members": {str(i): int(c) for i, c in zip(ids, labels, strict=True)},
                    "sizes": [int((labels == c).sum()) for c in range(self.k)],
                    "weights": [f"clusters/{name}_{c:02d}.pt" for c in range(self.k)],
                }
            )
            jobs += [
                (name, offset + c, c, images.subset([j for j, lab in enumerate(labels) if lab == c]))
                for c in range(self.k)
            ]
            offset += self.k
        exporting = not context.trainer.get("fast_dev_run")
        total_fit, trained = 0.0, []
        bar = tqdm(
            jobs, desc=f"{self.name}: {len(jobs)} cluster AEs", unit="AE", disable=not context.progress
        )
        for name, ae_index, c, cluster in bar:
            L.seed_everything(context.seed + ae_index, workers=True)  # each AE its own seed: order-free
            module, trainer, seconds = self.fit_one(
                cluster, self.budget, context, run_dir / "clusters" / f"{name}_{c:02d}",
                checkpoints / "clusters" / f"{name}_{c:02d}", start,
            )  # fmt: skip
            total_fit += seconds
            loss = trainer.callback_metrics.get("train/loss")
            trained.append(
                {
                    "group": name,
                    "cluster": c,
                    "n_images": len(cluster),
                    "steps": int(trainer.global_step),
                    "train_loss": None if loss is None else float(loss),
                    "fit_seconds": seconds,
                }
            )
            exporting = exporting and trainer.is_global_zero
            if exporting:
                export_weights(
                    module.net.cpu(),
                    out / "clusters" / f"{name}_{c:02d}.pt",
                    extra={"group": name, "cluster": c, "n_images": len(cluster)},
                )
        if not exporting:
            return None
        log.info(
            "%s: %d AEs trained in %.1f s (%d optimiser steps)",
            self.name,
            len(jobs),
            total_fit,
            sum(t["steps"] for t in trained),
        )
        return {
            "descriptor": self.descriptor,
            "variant": self.variant,
            "k": self.k,
            "budget": self.budget.key(),
            "init": self.init,
            "groups": manifest_groups,
            "clusters": trained,
            "fit_seconds": total_fit,
        }

    def onnx_graphs(self, folder: Path, samples: ExportSamples) -> list[OnnxGraph]:
        """One ``ae_baseline_<group>_<cluster>.onnx`` per cluster AE: a decoded image of the samples'
        size -> its LoC (docs/architecture.md §6.7). Which AE serves a query is the manifest's clustering."""
        aes = ClusteredAEs(folder)
        h, w = samples.images[0].shape[:2]
        images = [
            torch.from_numpy(np.ascontiguousarray(im)) for im in samples.images if im.shape[:2] == (h, w)
        ]
        graphs = []
        for group in sorted(aes.manifest["groups"], key=lambda g: g["offset"]):
            for cluster in range(len(group["weights"])):
                index = group["offset"] + cluster

                def reference(image: torch.Tensor, index: int = index) -> list[torch.Tensor]:
                    return [aes.net.loc(to_tensor(image.numpy()), index)]

                graphs.append(
                    OnnxGraph(
                        name=f"{self.name}_{group['name']}_{cluster:02d}",
                        module=ReconstructionErrorGraph(
                            aes.net.models[index], aes.net.input_size, (h, w)
                        ).eval(),
                        input_names=("image",),
                        output_names=("loc",),
                        samples=[(im,) for im in images],
                        reference=reference,
                        description=(
                            f"image: RGB uint8 ({h}, {w}, 3) -> loc ({h}, {w}) float: /255, area resize to "
                            f"{list(aes.net.input_size)}, AE {index} (group {group['name']!r}, cluster "
                            f"{cluster}), L2 norm over colour channels of input - reconstruction, "
                            "bilinear resize back (align_corners=False)"
                        ),
                        extra={"group": group["name"], "cluster": cluster, "ae_index": index},
                    )
                )
        return graphs


class ClusteredAEs:
    """An exported AE baseline loaded for prediction: the k (per group) AEs and their clustering."""

    def __init__(self, folder: Path, map_location: str = "cpu") -> None:
        manifest = read_manifest(folder)
        if manifest is None:
            raise UserError(f"{folder}: no manifest.json (not an exported ae_baseline)")
        self.folder, self.manifest = folder, manifest
        try:
            groups = sorted(manifest["groups"], key=lambda g: g["offset"])
            weights = [folder / w for g in groups for w in g["weights"]]
            #: map image id -> AE index over every group (a map image is in exactly one group)
            self.ae_of_image = {
                int(image_id): g["offset"] + int(cluster)
                for g in groups
                for image_id, cluster in g["members"].items()
            }
            #: (total AEs, D) every group's centroids in AE-index order, for nearest-centroid selection
            self.centroids = np.concatenate([np.asarray(g["centroids"], dtype=np.float32) for g in groups])
        except (KeyError, TypeError, ValueError) as exc:
            raise UserError(f"{folder}/manifest.json: not an exported ae_baseline ({exc!r})") from exc
        self.net = ClusteredAutoencoders([load_network(w, map_location) for w in weights]).eval()


class SharedAETrainable:
    """``ae_baseline.init=shared``: one AE fit on every map reference (all seasons, every cluster), the
    starting point of every cluster AE, which then fine-tunes on its own cluster with ``budget``.

    Not the paper's (its cluster AEs start from scratch). Its own cache entry
    (``<cache>/models/<name>_shared/<key>/model.pt``), keyed by the module config, ``shared_budget``
    and ``batch_size``: every k, variant and cluster budget on the same map finds the same one.
    """

    def __init__(self, parent: AEBaselineTrainable) -> None:
        self.parent, self.name, self.checkpoint = parent, f"{parent.name}_shared", None

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        return {
            "module": to_plain(self.parent.module),
            "budget": self.parent.shared_budget.key(),
            "batch_size": self.parent.batch_size,
            "images": "every map reference",
        }

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        ids = sorted(r.id for r in bench.by_role("map"))
        if not ids:
            raise UserError(f"{bench.root}: the benchmark has no map images to train the AE baseline on")
        L.seed_everything(context.seed, workers=True)
        images = TensorImages.load(bench, ids, self.parent.input_size)
        module, trainer, seconds = self.parent.fit_one(
            images, self.parent.shared_budget, context, run_dir, checkpoints
        )
        if context.trainer.get("fast_dev_run") or not trainer.is_global_zero:
            return None
        export_weights(module.net.cpu(), out / WEIGHTS, extra={"n_images": len(ids)})
        log.info("%s: one AE on %d map images in %.1f s", self.name, len(ids), seconds)
        loss = trainer.callback_metrics.get("train/loss")
        return {
            "n_images": len(ids),
            "steps": int(trainer.global_step),
            "train_loss": None if loss is None else float(loss),
            "fit_seconds": seconds,
        }
