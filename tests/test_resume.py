"""A killed fit resumes from its last checkpoint when rerun with the same config and ends with the weights
an uninterrupted fit gives (CPU, deterministic): the generic AE and the AE baseline's cluster AEs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import lightning as L
import pytest
import torch
from helpers import compose
from hydra.utils import instantiate

import lcdicd_zoo.training.trainer as trainer_module
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.training import cache_entry, fit_and_publish

GENERIC = ["generic_ae.module.net.channels=[16,8,8]", "generic_ae.module.net.input_size=[32,32]",
           "generic_ae.batch_size=4", "generic_ae.max_epochs=4"]  # fmt: skip
BASELINE = ["model=ae_baseline", "ae_baseline.k=2", "ae_baseline.batch_size=4",
            "ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=3", "ae_baseline.init=scratch",
            "ae_baseline.module.net.channels=[16,8,8]", "ae_baseline.module.net.input_size=[32,32]",
            "ae_baseline.kmeans.n_init=1"]  # fmt: skip
#: a budget in optimiser steps with the shared init and the converge rule's state in the checkpoint
STEPS = [*BASELINE, "ae_baseline.budget.kind=converge", "ae_baseline.budget.steps=9",
         "ae_baseline.budget.window=2", "ae_baseline.budget.patience=2", "ae_baseline.init=shared",
         "ae_baseline.shared_budget.kind=epochs", "ae_baseline.shared_budget.epochs=1"]  # fmt: skip


class Killed(RuntimeError):
    pass


class KillAfter(L.Callback):
    """Raises at the end of the n-th training epoch of the process, after its checkpoint was saved."""

    def __init__(self, counter: list[int], n: int) -> None:
        self.counter, self.n = counter, n

    def on_train_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self.counter[0] += 1
        if self.counter[0] == self.n:
            raise Killed(f"killed after epoch {trainer.current_epoch}")


def _weights(folder: Path) -> dict[str, dict[str, torch.Tensor]]:
    return {
        str(p.relative_to(folder)): torch.load(p, weights_only=True)["state_dict"]
        for p in sorted(folder.rglob("*.pt"))
    }


@pytest.mark.parametrize(
    ("overrides", "kill_at"),
    [(GENERIC, 2), (BASELINE, 5), (STEPS, 4)],
    ids=["generic_ae", "ae_baseline", "ae_baseline_converge_shared"],
)
def test_a_killed_fit_resumes_to_the_uninterrupted_weights(
    tiny_benchmark, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog, overrides, kill_at
) -> None:
    """generic_ae: 4 epochs, killed at the end of epoch 1 (its resume.ckpt holds epoch 0: the checkpoint
    callback runs last), resumed at epoch 1. ae_baseline: 2 AEs x 3 epochs, killed in the 2nd AE's 2nd
    epoch: the 1st AE resumes at its end (nothing left to train), the 2nd from its epoch 0.
    ae_baseline_converge_shared: the shared AE (1 epoch, its own entry, published before the kill), then
    2 AEs of at most 9 steps, killed at the process's 4th epoch end; the stopping rule's state resumes too."""
    cfg = compose("train", overrides)
    name = "generic_ae" if overrides is GENERIC else "ae_baseline"
    trainer = {**to_plain(cfg.trainer), "enable_progress_bar": False}

    def context(cache: str) -> RunContext:
        return RunContext(seed=0, trainer=trainer, cache_dir=str(tmp_path / cache), work_dir=tmp_path / "w")

    def model():
        return instantiate(compose("train", overrides)[name])

    straight = fit_and_publish(model(), tiny_benchmark, context("a"), tmp_path / "run_a")
    counter, build = [0], trainer_module.build_trainer

    def with_kill(*args, **kwargs):
        t = build(*args, **kwargs)
        t.callbacks.insert(0, KillAfter(counter, kill_at))
        return t

    monkeypatch.setattr(trainer_module, "build_trainer", with_kill)
    with pytest.raises(Killed):
        fit_and_publish(model(), tiny_benchmark, context("b"), tmp_path / "run_b1")
    monkeypatch.setattr(trainer_module, "build_trainer", build)
    entry = cache_entry(model(), tiny_benchmark, context("b"))
    assert not entry.folder.exists() and list(entry.partial.rglob("resume.ckpt"))
    with caplog.at_level("INFO", logger="lcdicd_zoo.training.trainer"):
        resumed = fit_and_publish(model(), tiny_benchmark, context("b"), tmp_path / "run_b2")
    assert any(r.getMessage().startswith("resuming the fit from") for r in caplog.records)
    assert not entry.partial.exists()
    a, b = _weights(straight), _weights(resumed)
    assert a.keys() == b.keys() and len(a) == (1 if name == "generic_ae" else 2)
    for f in a:
        assert all(torch.equal(a[f][k], b[f][k]) for k in a[f]), f


TRAIN = [
    "train",
    "data=synthetic_tiny",
    *GENERIC[:-1],
    "generic_ae.max_epochs=25",
    "trainer.enable_progress_bar=false",
]


@pytest.mark.long
def test_sigkill_then_rerun_the_train_command(tmp_path: Path) -> None:
    """The real thing: ``train`` killed with SIGKILL once its first checkpoint is on disk, then rerun
    (three CLI runs: out of the default run; the in-process test above covers the same resume path)."""
    env = {**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")}
    cmd = [sys.executable, "-m", "lcdicd_zoo", *TRAIN]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    first = subprocess.Popen([*cmd, f"hydra.run.dir={tmp_path / 'r1'}"], cwd=tmp_path, env=env, **quiet,
                             start_new_session=True)  # fmt: skip
    models = tmp_path / "cache" / "models" / "generic_ae"
    deadline = time.monotonic() + 240
    while (
        not list(models.glob("*.partial/resume.ckpt"))
        and first.poll() is None
        and time.monotonic() < deadline
    ):
        time.sleep(0.02)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    ckpt = torch.load(next(models.glob("*.partial/resume.ckpt")), weights_only=True)  # plain values only
    assert ckpt["epoch"] < 24 and not [p for p in models.iterdir() if p.name[0] != "." and "." not in p.name]
    second = subprocess.run([*cmd, f"hydra.run.dir={tmp_path / 'r2'}"], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=600)  # fmt: skip
    assert second.returncode == 0, second.stderr[-3000:]
    assert "resuming the fit from" in second.stdout + second.stderr and not list(models.glob("*.partial"))
    env["LCDICD_ZOO_CACHE"] = str(tmp_path / "straight")
    third = subprocess.run([*cmd, f"hydra.run.dir={tmp_path / 'r3'}"], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=600)  # fmt: skip
    assert third.returncode == 0 and "resuming" not in third.stdout + third.stderr
    got = next(p for p in models.glob("*/model.pt"))
    want = tmp_path / "straight" / "models" / "generic_ae" / got.parent.name / "model.pt"
    w1, w2 = (
        torch.load(got, weights_only=True)["state_dict"],
        torch.load(want, weights_only=True)["state_dict"],
    )
    assert all(torch.equal(w1[k], w2[k]) for k in w1)
