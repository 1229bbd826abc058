"""The generic AE: network shapes, a training run that learns, determinism, weights round trip, CLI."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from helpers import compose
from omegaconf import OmegaConf

from lcdicd_zoo.models.generic_ae.lightning_model import GenericAE, export_weights, load_network, preview_grid
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder
from lcdicd_zoo.models.generic_ae.train import train_generic_ae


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
    path = export_weights(net, kwargs, tmp_path / "m.pt")
    payload = torch.load(path, weights_only=True)  # no pickled code: plain tensors and primitives
    assert payload["network"] == kwargs
    x = torch.rand(2, 3, 32, 32)
    torch.testing.assert_close(load_network(path).encode(x), net.encode(x))


def test_preview_grid_layout() -> None:
    imgs = torch.zeros(4, 3, 2, 3)
    imgs[3] = 1.0  # bottom-right tile white
    grid = preview_grid(imgs, rows=2)
    assert grid.shape == (4, 6, 3) and grid[2:, 3:].min() == 255 and grid[:2].max() == 0


def _ae_cfg(**over) -> dict:
    cfg = OmegaConf.to_container(compose("train").generic_ae, resolve=True)
    cfg.update(
        {"network": {**cfg["network"], "channels": [16, 8, 8], "input_size": [32, 32]}, "batch_size": 8}
    )
    cfg.update(over)
    return cfg


def _trainer(**over) -> dict:
    t = OmegaConf.to_container(compose("train").trainer, resolve=True)
    t.update({"enable_progress_bar": False, **over})
    return t


def _train_mse(net: ConvAutoencoder, bench) -> float:
    from lcdicd_zoo.data.datamodule import to_tensor

    x = torch.stack([to_tensor(bench.load_image(r), net.input_size) for r in bench.by_role("train")])
    with torch.no_grad():
        return float(((net.eval()(x).reconstruction - x) ** 2).mean())


def test_training_lowers_the_loss_and_is_deterministic(tiny_benchmark, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    torch.manual_seed(0)
    before = _train_mse(
        GenericAE(network={"channels": [16, 8, 8], "input_size": [32, 32]}).net, tiny_benchmark
    )
    m1, folder1 = train_generic_ae(
        tiny_benchmark, _ae_cfg(lr=0.01), _trainer(max_epochs=30), 0, tmp_path / "a"
    )
    after = _train_mse(m1.net, tiny_benchmark)
    assert after < 0.5 * before, (before, after)
    m2, folder2 = train_generic_ae(
        tiny_benchmark, _ae_cfg(lr=0.01), _trainer(max_epochs=30), 0, tmp_path / "b"
    )
    assert folder1 == folder2  # same benchmark, config and seed -> same cache key
    for (k, a), (_, b) in zip(m1.net.state_dict().items(), m2.net.state_dict().items(), strict=True):
        assert torch.equal(a, b), k
    m3, _ = train_generic_ae(tiny_benchmark, _ae_cfg(), _trainer(max_epochs=1), 1, tmp_path / "c")
    assert not torch.equal(m3.net.encoder[0].weight, m1.net.encoder[0].weight)
    # exported artefacts: weights, manifest, Lightning's last.ckpt, CSV log, previews
    assert (folder1 / "model.pt").is_file() and (folder1 / "manifest.json").is_file()
    assert (tmp_path / "a" / "checkpoints" / "last.ckpt").is_file()
    assert list((tmp_path / "a" / "logs").glob("version_*/metrics.csv"))
    assert list((tmp_path / "a" / "previews").glob("recon_epoch*.png"))
    torch.testing.assert_close(
        load_network(folder1 / "model.pt").encoder[0].weight, m1.net.encoder[0].weight.cpu()
    )


def test_fast_dev_run_exports_nothing(tiny_benchmark, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    module, folder = train_generic_ae(
        tiny_benchmark, _ae_cfg(), _trainer(fast_dev_run=True), 0, tmp_path / "r"
    )
    assert folder is None and not (tmp_path / "cache").exists()
