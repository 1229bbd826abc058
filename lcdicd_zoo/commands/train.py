"""``python -m lcdicd_zoo train model=<generic_ae|ae_baseline>``: train and export to the model cache."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from lightning.pytorch.utilities import rank_zero_only
from omegaconf import DictConfig, OmegaConf

from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.errors import ConfigError

log = logging.getLogger(__name__)

MODELS = ("generic_ae", "ae_baseline")


def run(cfg: DictConfig) -> dict:
    name = cfg.model.name
    if name not in MODELS:
        raise ConfigError(f"model={name!r}: expected one of {MODELS}")
    out_dir = Path(cfg.output_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bench, _ = load_from_config(cfg.data, progress=True)
    trainer = OmegaConf.to_container(cfg.trainer, resolve=True)
    seed = int(cfg.seed)
    if name == "generic_ae":
        from lcdicd_zoo.models.generic_ae.train import train_generic_ae

        ae_cfg = OmegaConf.to_container(cfg.generic_ae, resolve=True)
        _, folder = train_generic_ae(bench, ae_cfg, trainer, seed, out_dir)
    else:
        from lcdicd_zoo.models.ae_baseline.train import train_ae_baseline
        from lcdicd_zoo.models.generic_ae.train import find_or_train_generic_ae

        base_cfg = OmegaConf.to_container(cfg.ae_baseline, resolve=True)
        weights = None
        if base_cfg["descriptor"]["kind"] == "generic_ae":
            ae_cfg = OmegaConf.to_container(cfg.generic_ae, resolve=True)
            weights = find_or_train_generic_ae(
                bench, ae_cfg, trainer, seed, train_missing=True, work_dir=out_dir / "generic_ae"
            )
        folder = train_ae_baseline(bench, base_cfg, trainer, seed, out_dir, weights)
    result = {"model": name, "exported_to": str(folder) if folder else None, "run_dir": str(out_dir)}
    if rank_zero_only.rank != 0:  # a DDP worker: rank 0 exports and reports
        return result
    (out_dir / "train_result.json").write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    print(
        f"{name}: "
        + (f"exported to {folder}" if folder else "fast_dev_run: nothing exported")
        + f"; logs in {out_dir}"
    )
    return result
