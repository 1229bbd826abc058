"""The AE baseline's training budget (epochs, steps, converge) and initialisation (scratch, shared)."""

from __future__ import annotations

from pathlib import Path

import lightning as L
import pytest
import torch
from helpers import compose
from hydra.utils import instantiate
from torch.utils.data import DataLoader

import lcdicd_zoo.training.trainer as trainer_module
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.models.ae_baseline.trainable import AEBaselineTrainable, TensorImages
from lcdicd_zoo.store import read_manifest
from lcdicd_zoo.training import cache_entry, fit, fit_and_publish
from lcdicd_zoo.training.budget import Budget, ConvergenceStop, Plateau

SMALL = [
    "ae_baseline.budget.kind=epochs",  # the paper's budget and init: each test says what it changes
    "ae_baseline.init=scratch",
    "ae_baseline.shared_budget.kind=epochs",
    "ae_baseline.module.net.channels=[8,8]",
    "ae_baseline.module.net.input_size=[32,32]",
    "ae_baseline.batch_size=4",
    "ae_baseline.kmeans.n_init=1",
]


#: the generic AE with the cluster AEs' network (what init=generic_ae needs)
GENERIC = [
    "generic_ae.module.net.channels=[8,8]",
    "generic_ae.module.net.input_size=[32,32]",
    "generic_ae.batch_size=4",
    "generic_ae.max_epochs=1",
]


def model(*overrides: str) -> AEBaselineTrainable:
    return instantiate(compose("train", ["model=ae_baseline", *SMALL, *overrides]).ae_baseline)


def context(cache: Path) -> RunContext:
    t = {**to_plain(compose("train").trainer), "enable_progress_bar": False}
    return RunContext(seed=0, trainer=t, cache_dir=str(cache), work_dir=cache.parent / "work")


def weights(folder: Path) -> dict[str, dict[str, torch.Tensor]]:
    return {
        str(p.relative_to(folder)): torch.load(p, weights_only=True)["state_dict"]
        for p in sorted(folder.rglob("*.pt"))
    }


def same(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_plateau_stops_at_the_hand_worked_step() -> None:
    """window 2, patience 2, min_delta 0.05: window means 1.0 (best), 0.8 (< 0.95: best), 0.79
    (not < 0.76: 1 bad), 0.81 (2 bad: stop) -> the fit stops after step 8, before the 0.5s come."""
    rule = Plateau(patience=2, window=2, min_delta=0.05)
    losses = [1.0, 1.0, 0.8, 0.8, 0.79, 0.79, 0.81, 0.81, 0.5, 0.5, 0.4, 0.4]
    stops = [rule.update(x) for x in losses]
    assert stops.index(True) == 7 and rule.stopped_at == 8
    # an improvement resets the count: 1.0, 0.99 (bad), 0.5 (best), 0.5 (bad), 0.5 (bad: stop at 10)
    rule = Plateau(patience=2, window=2, min_delta=0.05)
    stops = [rule.update(x) for x in [1.0, 1.0, 0.99, 0.99, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]]
    assert stops.index(True) == 9 and rule.stopped_at == 10


class Scripted(L.LightningModule):
    """A loss read off a script, one value per optimiser step (plus 0 x a parameter, so it trains)."""

    def __init__(self, script: list[float]) -> None:
        super().__init__()
        self.w, self.script = torch.nn.Parameter(torch.zeros(1)), script

    def training_step(self, batch, batch_idx):
        return self.w.sum() * 0.0 + self.script[self.global_step]

    def configure_optimizers(self):
        return torch.optim.SGD(self.parameters(), lr=0.1)


def test_converge_stops_the_lightning_fit_at_the_scripted_step(tmp_path: Path) -> None:
    """The same script as above through a real Trainer: 8 optimiser steps of a 100-step cap, over
    epochs of 3 batches (so it stops in the middle of the third epoch)."""
    budget = Budget(kind="converge", steps=100, patience=2, window=2, min_delta=0.05)
    script = [1.0, 1.0, 0.8, 0.8, 0.79, 0.79, 0.81, 0.81] + [0.5] * 92
    loader = DataLoader(torch.zeros(3, 1), batch_size=1)
    trainer_cfg = {**to_plain(compose("train").trainer), "enable_progress_bar": False}

    def run() -> L.Trainer:
        return fit(
            Scripted(script), loader, None, trainer_cfg, tmp_path / "run", budget.max_epochs(3),
            progress=False, checkpoint_dir=tmp_path / "ckpt", lean=True, callbacks=budget.callbacks(),
        )[0]  # fmt: skip

    assert run().global_step == 8
    # the rule's state is in resume.ckpt: a rerun resumes from the stopped end and trains nothing more
    assert [type(c).__name__ for c in budget.callbacks()] == ["StepCap", ConvergenceStop.__name__]
    assert run().global_step == 8


def test_steps_budget_gives_every_cluster_the_same_number_of_optimiser_steps(
    tiny_benchmark, tmp_path
) -> None:
    """k=3 clusters of different sizes, batch 4: kind=steps, steps=7 gives each exactly 7 steps; kind=epochs,
    epochs=2 gives 2 * ceil(n / 4) (the paper's: fewer for a smaller cluster); T_max follows the budget."""
    steps = model("ae_baseline.k=3", "ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=7")
    manifest = read_manifest(fit_and_publish(steps, tiny_benchmark, context(tmp_path / "c"), tmp_path / "r"))
    sizes = [c["n_images"] for c in manifest["clusters"]]
    assert len(set(sizes)) > 1, sizes  # the tiny map's clusters differ in size
    assert [c["steps"] for c in manifest["clusters"]] == [7, 7, 7]
    assert manifest["budget"] == {"kind": "steps", "steps": 7}
    cfg = steps.module_config(steps.budget)
    assert cfg.scheduler.T_max == 7 and cfg.scheduler_interval == "step"
    epochs = model("ae_baseline.k=3", "ae_baseline.budget.epochs=2")
    manifest = read_manifest(
        fit_and_publish(epochs, tiny_benchmark, context(tmp_path / "c"), tmp_path / "r2")
    )
    assert [c["steps"] for c in manifest["clusters"]] == [
        2 * -(-c["n_images"] // 4) for c in manifest["clusters"]
    ]
    cfg = epochs.module_config(epochs.budget)
    assert cfg.scheduler.T_max == 2 and cfg.scheduler_interval == "epoch"


def test_steps_budget_anneals_the_learning_rate_to_zero_at_the_last_step(tiny_benchmark, tmp_path) -> None:
    """CosineAnnealingLR stepped per optimiser step with T_max = steps: lr 0 after the last one."""
    m = model("ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=5")
    images = TensorImages.load(
        tiny_benchmark, sorted(r.id for r in tiny_benchmark.by_role("map"))[:6], (32, 32)
    )
    _, trainer, _ = m.fit_one(images, m.budget, context(tmp_path / "c"), tmp_path / "r", tmp_path / "k")
    assert trainer.global_step == 5
    assert trainer.optimizers[0].param_groups[0]["lr"] == pytest.approx(0.0, abs=1e-12)


def test_budget_and_init_are_part_of_the_key(tiny_benchmark, tmp_path: Path) -> None:
    ctx = context(tmp_path / "c")
    folders = {
        cache_entry(model(*o), tiny_benchmark, ctx).folder
        for o in [
            (),
            ("ae_baseline.budget.epochs=3",),
            ("ae_baseline.budget.kind=steps",),
            ("ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=10"),
            ("ae_baseline.budget.kind=converge",),
            ("ae_baseline.budget.kind=converge", "ae_baseline.budget.patience=5"),
            ("ae_baseline.init=shared",),
            ("ae_baseline.init=shared", "ae_baseline.shared_budget.epochs=3"),
            ("ae_baseline.init=generic_ae", *GENERIC),
            ("ae_baseline.init=generic_ae", *GENERIC, "generic_ae.max_epochs=2"),
        ]
    }
    assert len(folders) == 10
    # keys a kind does not read leave its key alone (epochs ignores steps; steps ignores patience)
    assert (
        cache_entry(model("ae_baseline.budget.steps=10"), tiny_benchmark, ctx).folder
        == cache_entry(model(), tiny_benchmark, ctx).folder
    )


def capture_fit_starts(monkeypatch) -> tuple[list[dict[str, torch.Tensor]], object]:
    """Patch the Trainer builder so every fit records its network's weights when it starts; returns
    that list and the original builder (to undo the patch)."""
    starts: list[dict[str, torch.Tensor]] = []

    class Capture(L.Callback):
        def on_train_start(self, trainer, pl_module) -> None:
            starts.append({k: v.detach().clone() for k, v in pl_module.net.state_dict().items()})

    build = trainer_module.build_trainer

    def with_capture(*args, **kwargs):
        t = build(*args, **kwargs)
        t.callbacks.insert(0, Capture())
        return t

    monkeypatch.setattr(trainer_module, "build_trainer", with_capture)
    return starts, build


def test_shared_init_starts_every_cluster_from_the_shared_weights(
    tiny_benchmark, tmp_path, monkeypatch
) -> None:
    """init=shared: the shared AE is fit once (its own cache entry, found again by another k), and every
    cluster AE's network holds exactly its weights when its fit starts; the result is deterministic."""
    starts, build = capture_fit_starts(monkeypatch)
    overrides = ("ae_baseline.init=shared", "ae_baseline.shared_budget.epochs=2",
                 "ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=3")  # fmt: skip
    ctx = context(tmp_path / "c")
    m = model("ae_baseline.k=2", *overrides)
    folder = fit_and_publish(m, tiny_benchmark, ctx, tmp_path / "r")
    shared_folder = cache_entry(m.shared_model(), tiny_benchmark, ctx).folder
    shared = torch.load(shared_folder / "model.pt", weights_only=True)["state_dict"]
    assert len(starts) == 3  # the shared fit, then two clusters
    assert not same(starts[0], shared)  # the shared AE itself starts from a fresh network
    assert all(same(s, shared) for s in starts[1:])
    trained = weights(folder)
    assert all(not same(w, shared) for w in trained.values())  # and each fine-tunes away from it
    assert read_manifest(folder)["key"]["shared_model"] == shared_folder.name
    # k=3 on the same map finds the same shared AE (one fit more: none for the shared AE)
    starts.clear()
    fit_and_publish(model("ae_baseline.k=3", *overrides), tiny_benchmark, ctx, tmp_path / "r3")
    assert len(starts) == 3 and all(same(s, shared) for s in starts)
    # determinism: another cache, the same seed -> the same shared and cluster weights
    monkeypatch.setattr(trainer_module, "build_trainer", build)
    again = fit_and_publish(
        model("ae_baseline.k=2", *overrides), tiny_benchmark, context(tmp_path / "d"), tmp_path / "r4"
    )
    b = weights(again)
    assert trained.keys() == b.keys() and all(same(trained[f], b[f]) for f in trained)


def test_generic_ae_init_starts_every_cluster_from_the_generic_ae(
    tiny_benchmark, tmp_path, monkeypatch
) -> None:
    """init=generic_ae: the generic AE (train role) is found or fit once, and both cluster AEs start from
    exactly its network weights; its cache key is part of the baseline's."""
    starts, _ = capture_fit_starts(monkeypatch)
    ctx = context(tmp_path / "c")
    m = model("ae_baseline.k=2", "ae_baseline.init=generic_ae", *GENERIC,
              "ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=2")  # fmt: skip
    folder = fit_and_publish(m, tiny_benchmark, ctx, tmp_path / "r")
    generic = m.start_model()
    generic_folder = cache_entry(generic, tiny_benchmark, ctx).folder
    start = generic.load(generic_folder).state_dict()
    assert len(starts) == 3  # the generic AE's own fit, then two clusters
    assert all(same(s, start) for s in starts[1:])
    assert read_manifest(folder)["key"]["start_model"] == generic_folder.name


def test_generic_ae_init_refuses_another_network(tiny_benchmark, tmp_path: Path) -> None:
    m = model("ae_baseline.init=generic_ae")  # SMALL cluster AEs, the default (large) generic AE
    with pytest.raises(ConfigError, match=r"ae_baseline.init=generic_ae needs the cluster AE's network"):
        cache_entry(m, tiny_benchmark, context(tmp_path / "c"))


def test_steps_and_converge_are_deterministic(tiny_benchmark, tmp_path: Path) -> None:
    for kind in ("steps", "converge"):
        o = ("ae_baseline.k=2", f"ae_baseline.budget.kind={kind}", "ae_baseline.budget.steps=8",
             "ae_baseline.budget.window=2", "ae_baseline.budget.patience=1")  # fmt: skip
        a = fit_and_publish(model(*o), tiny_benchmark, context(tmp_path / f"a{kind}"), tmp_path / f"ra{kind}")
        b = fit_and_publish(model(*o), tiny_benchmark, context(tmp_path / f"b{kind}"), tmp_path / f"rb{kind}")
        wa, wb = weights(a), weights(b)
        assert wa.keys() == wb.keys() and all(same(wa[f], wb[f]) for f in wa), kind
        steps = [c["steps"] for c in read_manifest(a)["clusters"]]
        assert steps == [c["steps"] for c in read_manifest(b)["clusters"]] and max(steps) <= 8, kind
