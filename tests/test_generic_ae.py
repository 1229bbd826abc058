"""The generic AE: network shapes, a training run that learns, determinism, weights round trip, CLI."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import torch
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.models.generic_ae.lightning_model import preview_grid
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder
from lcdicd_zoo.models.generic_ae.trainable import GenericAETrainable
from lcdicd_zoo.models.generic_ae.weights import export_weights, load_network
from lcdicd_zoo.training import cache_entry, find_or_fit, fit_and_publish


@pytest.mark.parametrize(
    ("size", "channels", "dim"),
    [
        ((256, 256), (128, 64, 32, 16), 16 * 16 * 16),  # the paper's AE: 4096-d feature
        ((128, 128), (128, 64, 32, 16), 16 * 8 * 8),
        ((96, 128), (128, 64, 32, 16), 16 * 6 * 8),
        ((64, 64), (32, 16, 8), 8 * 8 * 8),  # three stages: 64 / 2**3 = 8
    ],
)
def test_shapes_and_feature_dim(size, channels, dim) -> None:
    net = ConvAutoencoder(channels=channels, input_size=size).eval()
    x = torch.rand(2, 3, *size)
    out = net(x)
    assert out.reconstruction.shape == x.shape
    assert 0 <= float(out.reconstruction.detach().min()) and float(out.reconstruction.detach().max()) <= 1
    assert out.bottleneck.shape == (
        2,
        channels[-1],
        size[0] // 2 ** len(channels),
        size[1] // 2 ** len(channels),
    )
    f = net.encode(x)
    assert f.shape == (2, dim) == (2, net.feature_dim)
    torch.testing.assert_close(net.encode(x, normalize=True).norm(dim=1), torch.ones(2))


def test_bad_sizes_are_refused() -> None:
    with pytest.raises(ValueError, match="divisible by 2\\*\\*len\\(channels\\) = 16"):
        ConvAutoencoder(input_size=(100, 100))
    with pytest.raises(ValueError, match="expected input \\(B, 3, 64, 64\\)"):
        ConvAutoencoder(input_size=(64, 64))(torch.rand(1, 3, 32, 32))


def test_weights_round_trip_with_weights_only(tmp_path: Path) -> None:
    kwargs = {
        "channels": [16, 8],
        "input_size": [32, 32],
        "norm": "batch",
        "kernel_size": 3,
        "in_channels": 3,
    }
    net = ConvAutoencoder(**kwargs).eval()
    assert net.init_args == kwargs
    path = export_weights(net, tmp_path / "m.pt")
    payload = torch.load(path, weights_only=True)  # no pickled code: plain tensors and primitives
    assert payload["network"] == kwargs
    x = torch.rand(2, 3, 32, 32)
    torch.testing.assert_close(load_network(path).encode(x), net.encode(x))


def test_preview_grid_layout() -> None:
    imgs = torch.zeros(4, 3, 2, 3)
    imgs[3] = 1.0  # bottom-right tile white
    grid = preview_grid(imgs, rows=2)
    assert grid.shape == (4, 6, 3) and grid[2:, 3:].min() == 255 and grid[:2].max() == 0


SMALL = [
    "generic_ae.module.net.channels=[16,8,8]",
    "generic_ae.module.net.input_size=[32,32]",
    "generic_ae.batch_size=8",
]


def small_model(*overrides: str) -> GenericAETrainable:
    """The shipped generic_ae config, shrunk: a 3-stage 32x32 AE (the same construction path as eval)."""
    return instantiate(compose("train", [*SMALL, *overrides]).generic_ae)


def context(tmp_path: Path, seed: int = 0, **trainer: object) -> RunContext:
    t = to_plain(compose("train").trainer)
    t.update({"enable_progress_bar": False, **trainer})
    return RunContext(seed=seed, trainer=t, cache_dir=str(tmp_path / "cache"), work_dir=tmp_path / "work")


def _train_mse(net: ConvAutoencoder, bench) -> float:
    from lcdicd_zoo.data.tensors import to_tensor

    x = torch.stack([to_tensor(bench.load_image(r), net.input_size) for r in bench.by_role("train")])
    with torch.no_grad():
        return float(((net.eval()(x).reconstruction - x) ** 2).mean())


def test_config_builds_the_module_all_the_way_down() -> None:
    """conf/model/generic_ae.yaml: trainable -> GenericAE -> ConvAutoencoder, Adam and a cosine schedule
    annealed over the model's own epoch budget (T_max interpolates max_epochs)."""
    model = small_model("generic_ae.max_epochs=7", "generic_ae.module.optimizer.lr=0.01")
    module = model.build_module()
    assert isinstance(module.net, ConvAutoencoder) and module.net.input_size == model.input_size == (32, 32)
    assert model.feature_dim == module.net.feature_dim == 8 * 4 * 4
    opt = module.hparams.optimizer(params=module.net.parameters())
    assert isinstance(opt, torch.optim.Adam) and opt.defaults["lr"] == 0.01
    assert module.hparams.scheduler(optimizer=opt).T_max == 7
    assert model.build_module().net is not module.net  # every fit gets a fresh network


def test_training_lowers_the_loss_and_is_deterministic(tiny_benchmark, tmp_path: Path) -> None:
    torch.manual_seed(0)
    before = _train_mse(ConvAutoencoder(channels=[16, 8, 8], input_size=[32, 32]), tiny_benchmark)
    model = small_model("generic_ae.module.optimizer.lr=0.01", "generic_ae.max_epochs=30")
    folder1 = fit_and_publish(model, tiny_benchmark, context(tmp_path), tmp_path / "a")
    after = _train_mse(model.load(folder1), tiny_benchmark)
    assert after < 0.5 * before, (before, after)
    # trained again from scratch into another cache: same key, same weights
    folder2 = fit_and_publish(model, tiny_benchmark, context(tmp_path / "other"), tmp_path / "b")
    assert folder1.name == folder2.name and folder1 != folder2  # same benchmark, config and seed
    w1 = torch.load(folder1 / "model.pt", weights_only=True)["state_dict"]
    w2 = torch.load(folder2 / "model.pt", weights_only=True)["state_dict"]
    assert w1.keys() == w2.keys() and all(torch.equal(w1[k], w2[k]) for k in w1)
    # train again into the same cache: the published entry is returned, nothing is trained or replaced
    assert fit_and_publish(model, tiny_benchmark, context(tmp_path), tmp_path / "again") == folder1
    assert not (tmp_path / "again").exists()
    other = fit_and_publish(small_model("generic_ae.max_epochs=1"), tiny_benchmark, context(tmp_path, seed=1),
                            tmp_path / "c")  # fmt: skip
    assert other != folder1
    assert not torch.equal(model.load(other).encoder[0].weight, model.load(folder1).encoder[0].weight)
    # exported artefacts: weights, manifest; in the run folder Lightning's checkpoints, CSV log, previews
    assert (folder1 / "model.pt").is_file() and (folder1 / "manifest.json").is_file()
    assert (tmp_path / "b" / "checkpoints" / "last.ckpt").is_file()
    assert (tmp_path / "b" / "checkpoints" / "resume.ckpt").is_file()
    assert not list((tmp_path / "cache" / "models" / "generic_ae").glob("*.partial"))
    assert list((tmp_path / "b" / "logs").glob("version_*/metrics.csv"))
    assert list((tmp_path / "b" / "previews").glob("recon_epoch*.png"))
    # eval's path finds what train published, and trains nothing
    assert find_or_fit(model, tiny_benchmark, replace(context(tmp_path), train_missing=False)) == folder1


def test_cache_key_follows_the_config(tiny_benchmark, tmp_path: Path) -> None:
    """Every weight-changing setting moves the key; display-only and worker settings do not."""
    ctx = context(tmp_path)
    base = cache_entry(small_model(), tiny_benchmark, ctx).folder
    changes = ["generic_ae.module.optimizer.lr=0.01", "generic_ae.max_epochs=3", "generic_ae.batch_size=4",
               "generic_ae.module.net.norm=group", "generic_ae.val_fraction=0.2"]  # fmt: skip
    for change in changes:
        assert cache_entry(small_model(change), tiny_benchmark, ctx).folder != base, change
    assert cache_entry(small_model("generic_ae.num_workers=2"), tiny_benchmark, ctx).folder == base
    assert (
        cache_entry(small_model(), tiny_benchmark, context(tmp_path, enable_progress_bar=True)).folder == base
    )
    assert (
        cache_entry(small_model(), tiny_benchmark, context(tmp_path, precision="bf16-mixed")).folder != base
    )
    assert cache_entry(small_model(), tiny_benchmark, context(tmp_path, seed=1)).folder != base


def test_fast_dev_run_exports_nothing(tiny_benchmark, tmp_path: Path) -> None:
    folder = fit_and_publish(
        small_model(), tiny_benchmark, context(tmp_path, fast_dev_run=True), tmp_path / "r"
    )
    assert folder is None and not (tmp_path / "cache").exists()


def test_missing_model_names_the_train_command_and_checkpoints_are_checked(
    tiny_benchmark, tmp_path: Path
) -> None:
    ctx = replace(context(tmp_path), train_missing=False)
    with pytest.raises(
        UserError, match=r"run `python -m lcdicd_zoo train model=generic_ae` with the same data"
    ):
        find_or_fit(small_model(), tiny_benchmark, ctx)
    given = small_model(f"generic_ae.checkpoint={tmp_path / 'nowhere'}")
    with pytest.raises(UserError, match=r"generic_ae.checkpoint=.*nowhere: no folder .*nowhere$"):
        find_or_fit(given, tiny_benchmark, ctx)


def test_trainer_max_epochs_is_refused_with_the_model_key(tiny_benchmark, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"set generic_ae.max_epochs / ae_baseline.budget"):
        fit_and_publish(small_model(), tiny_benchmark, context(tmp_path, max_epochs=2), tmp_path / "r")
    with pytest.raises(ConfigError, match=r"trainer.logger is set by lcdicd_zoo itself"):
        fit_and_publish(small_model(), tiny_benchmark, context(tmp_path, logger=False), tmp_path / "r")


def test_bad_trainer_keys_fail_before_any_work(tmp_path: Path) -> None:
    """From the command line: one clear message, exit status 2, nothing trained or generated."""
    import subprocess
    import sys

    for command in (["train", "model=generic_ae"], ["eval", "methods=[random]"]):
        r = subprocess.run(
            [sys.executable, "-m", "lcdicd_zoo", *command, "trainer.max_epochs=3",
             f"hydra.run.dir={tmp_path}/r", f"data.cache_dir={tmp_path}/cache"],
            cwd=tmp_path, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert r.returncode == 2 and "set generic_ae.max_epochs / ae_baseline.budget" in r.stderr, r.stderr
        assert "Traceback" not in r.stderr and not (tmp_path / "cache").exists()


def test_transfer_takes_the_entry_trained_on_another_benchmark(
    tiny_benchmark, real_pairs: Path, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """``generic_ae.checkpoint=<benchmark>`` on the converted fixture takes the entry trained on the
    tiny synthetic benchmark with the same config, seed and trainer (no training on the fixture):
    named by its folder, and by the cache's name ``synthetic/<folder name>`` (or a unique prefix) of
    a copy of it placed in the cache. Logged; the folder returned is that entry's."""
    import shutil

    from lcdicd_zoo.data.format_v1 import load_benchmark

    ctx = replace(context(tmp_path), train_missing=False)
    trained = fit_and_publish(small_model(), tiny_benchmark, ctx, tmp_path / "run")
    by_folder = small_model(f"generic_ae.checkpoint={tiny_benchmark.root}")
    with caplog.at_level("INFO", logger="lcdicd_zoo.training.cached_fit"):
        assert find_or_fit(by_folder, load_benchmark(real_pairs), ctx) == trained
    assert f"generic_ae: transfer: the generic_ae trained on {tiny_benchmark.root} ({trained})" in caplog.text
    cached = Path(ctx.cache_dir) / "synthetic" / "tiny-0123abcd"
    shutil.copytree(tiny_benchmark.root, cached)  # the same content: the same entry
    for name in ("synthetic/tiny-0123abcd", "synthetic/tiny-01"):
        assert (
            find_or_fit(small_model(f"generic_ae.checkpoint={name}"), load_benchmark(real_pairs), ctx)
            == trained
        )
    other = small_model(f"generic_ae.checkpoint={tiny_benchmark.root}", "generic_ae.max_epochs=2")
    with pytest.raises(UserError, match=r"no generic_ae trained on .* with this run's generic_ae\.\*, seed"):
        find_or_fit(other, load_benchmark(real_pairs), ctx)
