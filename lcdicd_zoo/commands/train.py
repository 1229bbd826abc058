"""``python -m lcdicd_zoo train model=<name>``: fit one model config and publish it to the model cache."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from lightning.pytorch.utilities import rank_zero_only
from omegaconf import DictConfig

from lcdicd_zoo.commands.preflight import one_line
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.schema import validate
from lcdicd_zoo.training import fit_and_publish, run_context
from lcdicd_zoo.training.trainer import trainer_kwargs

log = logging.getLogger(__name__)


def run(cfg: DictConfig) -> dict:
    name = HydraConfig.get().runtime.choices["model"]  # the model/ option; its config sits under <name>.*
    validate("train", cfg, model=name)
    try:
        model = instantiate(cfg[name])
    except InstantiationException as exc:
        raise ConfigError(f"{name}: cannot be built: {one_line(exc)}") from None
    trainer_kwargs(to_plain(cfg.trainer), model.max_epochs)  # a bad trainer key fails before any work
    out_dir = Path(cfg.output_dir)
    bench, _ = load_from_config(cfg.data, progress=True, on_mismatch=str(cfg.cache_on_mismatch))
    if hasattr(model, "check_data"):  # what the model learns from is there: refused before any work
        model.check_data(bench)
    out_dir.mkdir(parents=True, exist_ok=True)
    context = run_context(cfg, out_dir)
    folder = fit_and_publish(model, bench, context, out_dir)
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
