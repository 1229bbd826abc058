"""Train the paper's AE baseline: k-means over the map's references, one AE per cluster, one manifest."""

from __future__ import annotations

import logging
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import lightning as L
from lightning.pytorch.utilities import rank_zero_only
from torch.utils.data import DataLoader
from tqdm.auto import tqdm

from lcdicd_zoo.data.datamodule import ImageDataset, collate_samples
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.models.ae_baseline.clustering import describe, fit_kmeans, session_groups
from lcdicd_zoo.models.artefacts import (
    artefact_dir,
    benchmark_fingerprint,
    find_or_train,
    publish,
    read_manifest,
)
from lcdicd_zoo.models.generic_ae.lightning_model import export_weights, load_network
from lcdicd_zoo.models.generic_ae.train import build_module, fit, fit_payload, network_kwargs

log = logging.getLogger(__name__)

KIND = "ae_baseline"


def cache_payload(
    bench: Benchmark,
    cfg: Mapping[str, Any],
    trainer_cfg: Mapping[str, Any],
    seed: int,
    generic_ae_weights: Path | None,
) -> dict[str, Any]:
    return {
        "kind": KIND,
        "benchmark": benchmark_fingerprint(bench),
        "k": int(cfg["k"]),
        "variant": cfg["variant"],
        "descriptor": dict(cfg["descriptor"]),
        "descriptor_weights": str(generic_ae_weights) if cfg["descriptor"]["kind"] == "generic_ae" else None,
        "kmeans": dict(cfg["kmeans"]),
        **fit_payload(cfg, trainer_cfg, seed),
    }


def cached_dir(bench, cfg, trainer_cfg, seed, generic_ae_weights=None) -> Path:
    return artefact_dir(
        KIND, cache_payload(bench, cfg, trainer_cfg, seed, generic_ae_weights), cfg.get("cache_dir")
    )


def train_ae_baseline(
    bench: Benchmark,
    cfg: Mapping[str, Any],
    trainer_cfg: Mapping[str, Any],
    seed: int,
    run_dir: Path,
    generic_ae_weights: Path | None = None,
) -> Path | None:
    """Cluster the map, fit one AE per cluster, export weights and manifest to the cache folder.

    A cluster with fewer images than ``batch_size`` trains on one smaller batch per epoch (every
    image is seen once per epoch); the number of optimiser steps per epoch is ceil(n / batch_size).
    Returns the folder (None under ``trainer.fast_dev_run``: a smoke run exports nothing).
    """
    L.seed_everything(seed, workers=True)
    k = int(cfg["k"])
    desc_cfg = cfg["descriptor"]
    net = load_network(generic_ae_weights) if desc_cfg["kind"] == "generic_ae" else None
    groups = session_groups(bench, cfg["variant"])
    if not groups:
        raise UserError(f"{bench.root}: the benchmark has no map images to train the AE baseline on")
    payload = cache_payload(bench, cfg, trainer_cfg, seed, generic_ae_weights)
    folder = cached_dir(bench, cfg, trainer_cfg, seed, generic_ae_weights)
    tmp = folder.with_name(folder.name + ".tmp")
    # Under DDP every rank runs this function; only rank 0 writes the export (others would race on tmp).
    is_zero = rank_zero_only.rank == 0
    if is_zero:
        shutil.rmtree(tmp, ignore_errors=True)
    net_kwargs = network_kwargs(cfg)
    manifest_groups, offset, total_fit = [], 0, 0.0
    jobs = []
    for name, ids in groups.items():
        images = [bench.load_image(i) for i in ids]
        desc = describe(images, desc_cfg["kind"], desc_cfg["size"], net)
        labels, centroids = fit_kmeans(
            desc, k, seed, int(cfg["kmeans"]["n_init"]), int(cfg["kmeans"]["max_iter"]), what=f"map ({name})"
        )
        members = {str(i): int(c) for i, c in zip(ids, labels, strict=True)}
        manifest_groups.append(
            {
                "name": name,
                "offset": offset,
                "centroids": centroids.tolist(),
                "members": members,
                "sizes": [int((labels == c).sum()) for c in range(k)],
                "weights": [f"clusters/{name}_{c:02d}.pt" for c in range(k)],
            }
        )
        jobs += [
            (name, offset + c, c, [i for i, lab in zip(ids, labels, strict=True) if lab == c])
            for c in range(k)
        ]
        offset += k
    fast = bool(trainer_cfg.get("fast_dev_run"))
    for name, ae_index, c, ids in tqdm(jobs, desc=f"ae_baseline: {len(jobs)} cluster AEs", unit="AE"):
        L.seed_everything(seed + ae_index, workers=True)  # each AE its own seed: order-free, reproducible
        records = [bench.image(i) for i in ids]
        ds = ImageDataset(bench, records, net_kwargs["input_size"])
        loader = DataLoader(
            ds,
            batch_size=int(cfg["batch_size"]),
            shuffle=True,
            collate_fn=collate_samples,
            num_workers=int(cfg.get("num_workers", 0)),
        )
        module = build_module(cfg, None)
        trainer, seconds = fit(
            module,
            loader,
            None,
            trainer_cfg,
            run_dir / "clusters" / f"{name}_{c:02d}",
            cfg["max_epochs"],
            progress=bool(cfg.get("inner_progress", False)),
        )
        total_fit += seconds
        if not fast and trainer.is_global_zero:
            export_weights(
                module.net.cpu(),
                net_kwargs,
                tmp / "clusters" / f"{name}_{c:02d}.pt",
                extra={"group": name, "cluster": c, "n_images": len(ids)},
            )
    if fast or not is_zero:
        if fast and is_zero:
            log.info("ae_baseline: fast_dev_run, nothing exported")
            shutil.rmtree(tmp, ignore_errors=True)
        return None
    publish(
        tmp,
        folder,
        {
            "kind": KIND,
            "key": payload,
            "descriptor": dict(desc_cfg),
            "variant": cfg["variant"],
            "k": k,
            "groups": manifest_groups,
            "fit_seconds": total_fit,
            "run_dir": str(run_dir),
        },
        run_dir,
    )
    log.info("ae_baseline: %d AEs trained in %.1f s, exported to %s", len(jobs), total_fit, folder)
    return folder


def find_or_train_ae_baseline(
    bench: Benchmark,
    cfg: Mapping[str, Any],
    trainer_cfg: Mapping[str, Any],
    seed: int,
    *,
    train_missing: bool,
    work_dir: Path,
    generic_ae_weights: Path | None = None,
) -> Path:
    if cfg.get("checkpoint_dir"):
        folder = Path(cfg["checkpoint_dir"]).expanduser()
        if read_manifest(folder) is None:
            raise UserError(f"ae_baseline.checkpoint_dir={folder}: no manifest.json there")
        return folder
    return find_or_train(
        "ae_baseline",
        cached_dir(bench, cfg, trainer_cfg, seed, generic_ae_weights),
        lambda: train_ae_baseline(bench, cfg, trainer_cfg, seed, work_dir, generic_ae_weights),
        train_missing=train_missing,
        command=f"python -m lcdicd_zoo train model=ae_baseline ae_baseline.k={cfg['k']}",
    )
