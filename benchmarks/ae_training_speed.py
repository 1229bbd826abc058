"""Where the AE baseline's training time goes: seconds per 100 optimiser steps, stage by stage.

Run from a checkout, with the package installed:
``python benchmarks/ae_training_speed.py [--steps N] [--cluster N] [overrides of eval ...]``
(default: the default preset, ``conf/model/ae_baseline.yaml`` at its default size, 128x128, batch 16).

One cluster AE of ``--cluster`` map images (44: a k = 10 cluster of the default preset's 440
references, 3 optimiser steps per epoch) is timed several ways, ``--steps`` optimiser steps each
(rounded up to whole epochs), and every figure is scaled to 100 steps:

- ``data (files)``: the DataLoader over the image files (PNG decode, area resize, collate), no compute;
- ``data (tensors)``: the same batches from tensors held in memory;
- ``convolutions``: forward, MSE, backward and Adam on the real network in a plain loop (no Lightning);
- ``lightning, per step``: Lightning's own loop on a stub module (the real parameters, so the same
  optimiser and checkpoint sizes, but a loss that costs nothing), no logger, checkpoint or bar;
- ``logging``: what the CSV logger (and TensorBoard, when installed) adds on the stub;
- ``resume.ckpt every epoch`` and ``best + last.ckpt every epoch``: what the per-epoch checkpoints add
  on the stub (today the AE baseline writes all three; now only ``resume.ckpt``);
- ``per fit``: building the Trainer and entering / leaving ``fit`` once per cluster AE, on the stub,
  spread over the cluster's steps at the default budget (12 epochs);

then the two whole paths on the real network, ``--repeat`` times each, interleaved (the fastest
counts): ``total, before`` (the files' DataLoader and today's Trainer: loggers, three checkpoint
callbacks) and ``total, after`` (tensors in memory, the lean Trainer the AE baseline now uses). The
stages are measured separately, so they need not add up to the totals exactly. ``uptime`` is printed
before and after: the CPU may be shared, and every figure scales with what is left of it.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import logging
import os
import tempfile
import time
from pathlib import Path

import lightning as L
import torch
import torch.nn.functional as F
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger
from torch.utils.data import DataLoader

import lcdicd_zoo.training.trainer as trainer_module
from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.data.datamodule import ImageDataset, collate_samples
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.models.ae_baseline.trainable import TensorImages

for name in ("lightning", "lightning.pytorch", "lightning.fabric"):
    logging.getLogger(name).setLevel(logging.ERROR)


class Stub(L.LightningModule):
    """The real network's parameters and optimiser, a loss that costs nothing (no convolution)."""

    def __init__(self, net: torch.nn.Module, lr: float) -> None:
        super().__init__()
        self.net, self.lr = net, lr
        self.first = next(net.parameters())

    def training_step(self, batch, batch_idx):
        loss = (self.first.sum() * 0.0 + batch["image"].mean()) ** 2
        self.log("train/loss", loss, on_step=False, on_epoch=True, batch_size=len(batch["image"]))
        return loss

    def configure_optimizers(self):
        return torch.optim.Adam(self.net.parameters(), lr=self.lr)


def per_100(seconds: float, steps: int) -> float:
    return 100.0 * seconds / steps


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=30, help="optimiser steps per measurement (whole epochs)")
    ap.add_argument("--repeat", type=int, default=2, help="runs of each whole path (the fastest counts)")
    ap.add_argument("--cluster", type=int, default=44, help="map images in the timed cluster")
    ap.add_argument("overrides", nargs="*", help="hydra overrides of eval (e.g. data.generator.seed=1)")
    args = ap.parse_args()
    with initialize_config_dir(str(config_dir()), version_base=None):
        cfg = compose("eval", args.overrides)
    bench, _ = load_from_config(to_plain(cfg.data))
    model = instantiate(cfg.ae_baseline)
    trainer_cfg = {**to_plain(cfg.trainer), "enable_progress_bar": False, "enable_model_summary": False}
    records = sorted(bench.by_role("map"), key=lambda r: r.id)[: args.cluster]
    bs, size = model.batch_size, model.input_size
    per_epoch = -(-len(records) // bs)
    epochs = max(1, -(-args.steps // per_epoch))
    steps = epochs * per_epoch
    lr = float(cfg.ae_baseline.module.optimizer.lr)
    print(
        f"cluster of {len(records)} images, batch {bs}, {size[0]}x{size[1]}, {per_epoch} steps/epoch; "
        f"{steps} steps ({epochs} epochs) per measurement; torch threads {torch.get_num_threads()}"
    )
    print(f"uptime: {os.popen('uptime').read().strip()}")

    def files_loader() -> DataLoader:
        return DataLoader(ImageDataset(bench, records, size), batch_size=bs, shuffle=True,
                          collate_fn=collate_samples)  # fmt: skip

    images = TensorImages.load(bench, [r.id for r in records], size)

    def tensor_loader() -> DataLoader:
        return DataLoader(images, batch_size=bs, shuffle=True, collate_fn=collate_samples)

    def drain(make) -> None:
        for _ in range(epochs):
            for _batch in make():
                pass

    rows: list[tuple[str, float]] = []
    rows.append(("data (files)", per_100(timed(lambda: drain(files_loader)), steps)))
    rows.append(("data (tensors)", per_100(timed(lambda: drain(tensor_loader)), steps)))

    module = instantiate(model.module_config(model.budget))
    net = module.net
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    batch = next(iter(tensor_loader()))["image"]

    def conv_steps() -> None:
        for _ in range(steps):
            opt.zero_grad()
            F.mse_loss(net(batch).reconstruction, batch).backward()
            opt.step()

    conv_steps()  # warm-up (allocator, kernels)
    rows.append(("convolutions", per_100(timed(conv_steps), steps)))

    tmp = Path(tempfile.mkdtemp(prefix="ae_speed_"))

    def lightning_fit(kind: str, n_epochs: int) -> float:
        """The stub fitted by a Trainer: bare (no logger, no checkpoint), logs (CSV + TensorBoard
        loggers only), lean (the AE baseline's now: resume.ckpt only), today (loggers, best, last and
        resume checkpoints)."""
        stub = Stub(instantiate(model.module.net), lr)
        root = Path(tempfile.mkdtemp(dir=tmp))
        if kind in ("bare", "logs"):
            kw = trainer_module.trainer_kwargs(trainer_cfg, n_epochs)
            loggers = False
            if kind == "logs":
                loggers = [CSVLogger(str(root), name="logs")]  # as build_trainer: TensorBoard when installed
                if importlib.util.find_spec("tensorboard") is not None:
                    loggers.append(TensorBoardLogger(str(root), name="tensorboard"))
            trainer = L.Trainer(default_root_dir=str(root), logger=loggers, enable_checkpointing=False, **kw)
        else:
            trainer = trainer_module.build_trainer(
                trainer_cfg, root, n_epochs, monitor="train/loss", progress=False,
                checkpoint_dir=root / "ckpt", lean=kind == "lean",
            )  # fmt: skip
        loader = tensor_loader()
        return timed(lambda: trainer.fit(stub, train_dataloaders=loader))

    lightning_fit("bare", 1)  # warm-up
    bare = lightning_fit("bare", epochs)
    logs, lean, today = (lightning_fit(kind, epochs) for kind in ("logs", "lean", "today"))
    rows.append(("lightning, per step", per_100(bare, steps)))
    rows.append(("logging (CSV logger)", per_100(logs - bare, steps)))
    rows.append(("resume.ckpt every epoch", per_100(lean - bare, steps)))
    rows.append(("best + last.ckpt every epoch", per_100(today - logs - lean + bare, steps)))
    default_steps = 12 * per_epoch  # the default budget (12 epochs) of a cluster this size
    for kind in ("bare", "today"):  # one epoch: its steps are in `bare`; the rest is setup and teardown
        setup = lightning_fit(kind, 1) - (bare if kind == "bare" else today) / epochs
        rows.append(
            (f"per fit ({'bare' if kind == 'bare' else 'today'}'s Trainer)", per_100(setup, default_steps))
        )

    def whole(path: str) -> float:
        L.seed_everything(0)
        m = instantiate(model.module_config(model.budget))
        root = Path(tempfile.mkdtemp(dir=tmp))
        loader = files_loader() if path == "before" else tensor_loader()
        with contextlib.redirect_stderr(open(os.devnull, "w")):  # noqa: SIM115
            _, s = trainer_module.fit(
                m, loader, None, trainer_cfg, root, epochs, progress=False,
                checkpoint_dir=root / "ckpt", lean=path == "after",
            )  # fmt: skip
        return s

    totals: dict[str, list[float]] = {"before": [], "after": []}
    for _ in range(args.repeat):  # interleaved, so a change of the machine's load hits both alike
        for path in totals:
            totals[path].append(whole(path))
    for path, seconds in totals.items():
        rows.append((f"total, {path}", per_100(min(seconds), steps)))
    print(f"uptime: {os.popen('uptime').read().strip()}")
    width = max(len(r[0]) for r in rows)
    print(f"{'stage':<{width}}  s/100 steps")
    for name, value in rows:
        print(f"{name:<{width}}  {value:10.2f}")


if __name__ == "__main__":
    main()
