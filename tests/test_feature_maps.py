"""Dense feature maps (architecture §6.11): the generic AE's encoder stages, torchvision backbones with
local weights only, and feature_diff's distance."""

from __future__ import annotations

import math
import urllib.error
from pathlib import Path

import pytest
import torch
import torchvision
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.commands.eval import build_method
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.features.base import has_feature_map
from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.features.torchvision_backbone import TorchvisionBackbone
from lcdicd_zoo.models.feature_diff.detector import FeatureDiffDetector, feature_distance
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder


def ae_feature(map_layers: list[int]):
    cfg = compose("eval", ["data=synthetic_tiny", f"method.feature_diff.backbone.map_layers={map_layers}"])
    feature = instantiate(cfg.method.feature_diff.backbone)
    torch.manual_seed(0)
    feature.net = ConvAutoencoder(
        **{k: v for k, v in cfg.generic_ae.module.net.items() if k != "_target_"}
    ).eval()
    return feature


def test_generic_ae_feature_map_is_the_encoder_stages() -> None:
    """At the AE's 128 x 128 input, stage 2 is 64 channels at 32 x 32 and stage 3 is 32 at 16 x 16;
    [2, 3] concatenates stage 3 resized to stage 2's grid: 96 channels at 32 x 32."""
    images = torch.rand(2, 3, 72, 96)
    f2 = ae_feature([2])
    m2 = f2.feature_map(images)
    assert m2.shape == (2, 64, 32, 32)
    x = torch.nn.functional.interpolate(images, size=(128, 128), mode="bilinear", antialias=True)
    assert torch.allclose(m2, f2.net.encoder[:6](x), atol=1e-6)
    m23 = ae_feature([2, 3]).feature_map(images)
    assert m23.shape == (2, 96, 32, 32) and torch.allclose(m23[:, :64], m2, atol=1e-6)
    assert has_feature_map(f2) and not has_feature_map(ThumbnailFeature())


def test_torchvision_backbone_loads_local_weights_it_is_given(tmp_path: Path) -> None:
    """A state dict the test saves itself: the backbone equals that network cut after layer1."""
    torch.manual_seed(123)
    net = torchvision.models.resnet18(weights=None).eval()
    path = tmp_path / "resnet18.pth"
    torch.save(net.state_dict(), path)
    backbone = TorchvisionBackbone("resnet18", weights=str(path), layer="layer1", size=(32, 32))
    images = torch.rand(2, 3, 40, 48)
    x = (images - backbone.mean) / backbone.std
    want = net.layer1(net.maxpool(net.relu(net.bn1(net.conv1(x)))))
    with torch.no_grad():
        assert torch.allclose(backbone.feature_map(images), want, atol=1e-5)
    assert backbone.dim == 64 and backbone(torch.rand(3, 3, 32, 32)).shape == (3, 64)
    assert backbone.fingerprint()["weights"].startswith("file:")
    torch.save({"state_dict": net.state_dict()}, tmp_path / "ckpt.pt")  # a checkpoint holding one works too
    TorchvisionBackbone("resnet18", weights=str(tmp_path / "ckpt.pt"), layer="layer1")


def test_torchvision_backbone_refuses_bad_weights(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="no such file"):
        TorchvisionBackbone("resnet18", weights=str(tmp_path / "missing.pth"))
    torch.save(torchvision.models.resnet18(weights=None).state_dict(), tmp_path / "r18.pth")
    with pytest.raises(UserError, match="does not fit resnet34"):
        TorchvisionBackbone("resnet34", weights=str(tmp_path / "r18.pth"))
    with pytest.raises(ConfigError, match="has the child modules"):
        TorchvisionBackbone("resnet18", weights="random", layer="layer9")


def test_torchvision_default_weights_without_internet_is_a_clear_error(tmp_path: Path, monkeypatch) -> None:
    """DEFAULT, an empty hub cache, no network: one message naming the URL and where to put the file."""
    monkeypatch.setenv("TORCH_HOME", str(tmp_path / "torch"))

    def offline(*args, **kwargs):
        raise urllib.error.URLError("no network")

    monkeypatch.setattr(torch.hub, "urlopen", offline)
    with pytest.raises(
        UserError, match=r"could not download .*resnet18.*Without internet, copy that file to"
    ):
        TorchvisionBackbone("resnet18", weights="DEFAULT")


def test_feature_distance_by_hand() -> None:
    """One location: query (1, 0), reference (0, 1), unit already -> distance √2 everywhere after upsampling;
    normalisation makes (2, 0) vs (1, 0) a distance of 0."""
    maps = torch.tensor([[1.0, 0.0], [0.0, 1.0]]).reshape(2, 2, 1, 1)
    d = feature_distance(maps, (3, 4))
    assert d.shape == (3, 4) and torch.allclose(d, torch.full((3, 4), math.sqrt(2)))
    same = torch.tensor([[2.0, 0.0], [1.0, 0.0]]).reshape(2, 2, 1, 1)
    assert feature_distance(same, (2, 2)).abs().max() == 0
    assert feature_distance(same, (2, 2), normalize=False).flatten().tolist() == [1.0] * 4


def test_feature_diff_refuses_a_backbone_without_a_map() -> None:
    """Refused when the method is built, before any work, with the extractor named."""
    cfg = compose("eval", ["data=synthetic_tiny", "feature@method.feature_diff.backbone=thumbnail"])
    with pytest.raises(ConfigError, match="ThumbnailFeature has no spatial feature map"):
        build_method(cfg, "feature_diff")
    assert isinstance(instantiate(compose("eval").method.feature_diff), FeatureDiffDetector)


# (arch, the child layer=last resolves to, its channels = the vector feature's dim)
SLOW = pytest.mark.slow  # the large ones: 10-35 s each on a loaded 2-core machine
ARCHS = [
    ("resnet18", "layer4", 512),
    pytest.param("resnet50", "layer4", 2048, marks=SLOW),
    ("mobilenet_v3_small", "features", 576),
    pytest.param("mobilenet_v3_large", "features", 960, marks=SLOW),
    pytest.param("efficientnet_b0", "features", 1280, marks=SLOW),
    pytest.param("vgg16", "features", 512, marks=SLOW),
]


@pytest.mark.parametrize(("arch", "last", "dim"), ARCHS)
def test_torchvision_archs_cut_before_the_classifier(arch: str, last: str, dim: int, tmp_path: Path) -> None:
    """Random weights the test saves itself; layer=last keeps every child up to ``last`` and none of
    the head (avgpool, fc / classifier): the map equals the network's own convolutional trunk."""
    torch.manual_seed(7)
    net = torchvision.models.get_model(arch, weights=None).eval()
    path = tmp_path / f"{arch}.pth"
    torch.save(net.state_dict(), path)
    backbone = TorchvisionBackbone(arch, weights=str(path), layer="last", size=(64, 64))
    path.unlink()
    assert backbone.layer == last and backbone.dim == dim
    names = [n for n, _ in net.named_children()]
    assert len(backbone.body) == names.index(last) + 1
    images = torch.rand(2, 3, 64, 64)
    x = (images - backbone.mean) / backbone.std
    with torch.no_grad():
        if arch.startswith("resnet"):
            want = net.layer4(
                net.layer3(net.layer2(net.layer1(net.maxpool(net.relu(net.bn1(net.conv1(x)))))))
            )
        else:
            want = net.features(x)
        assert torch.allclose(backbone.feature_map(images), want, atol=1e-4)
        v = backbone(images)
    assert v.shape == (2, dim)
    gem = want.clamp(min=1e-6).pow(3).mean((2, 3)).pow(1 / 3)
    assert torch.allclose(v, torch.nn.functional.normalize(gem, dim=1), atol=1e-4)


def test_gem_pooling_by_hand() -> None:
    """One channel, locations (1, 2, 0, -1), p = 3: negatives clamp to 1e-6 (≈ 0), so
    ((1 + 8 + 0 + 0) / 4)^(1/3) = 2.25^(1/3) = 1.3104; p = 1 is their mean 0.75; avg pooling keeps the
    negative: (1 + 2 + 0 - 1) / 4 = 0.5."""
    from lcdicd_zoo.features.torchvision_backbone import gem

    x = torch.tensor([1.0, 2.0, 0.0, -1.0]).reshape(1, 1, 2, 2)
    assert torch.allclose(gem(x, 3.0), torch.tensor([[2.25 ** (1 / 3)]]), atol=1e-6)
    assert abs(2.25 ** (1 / 3) - 1.3104) < 1e-4
    assert torch.allclose(gem(x, 1.0), torch.tensor([[0.75]]), atol=1e-6)
    fake = TorchvisionBackbone(
        "resnet18", weights="random", layer="conv1", normalize=False, pool="gem", p=3.0
    )
    fake.body = torch.nn.Identity()  # the map is the standardised crop itself
    fake.mean.zero_()
    fake.std.fill_(1.0)
    assert torch.allclose(fake(x.expand(1, 3, 2, 2)), torch.full((1, 3), 2.25 ** (1 / 3)), atol=1e-6)
    fake.pool = "avg"
    assert torch.allclose(fake(x.expand(1, 3, 2, 2)), torch.full((1, 3), 0.5))
    assert fake.fingerprint()["pool"] == "avg"
    with pytest.raises(ConfigError, match="feature.pool=max"):
        TorchvisionBackbone("resnet18", weights="random", pool="max")


def test_torchvision_default_weights_offline_on_the_command_line(tmp_path: Path, monkeypatch) -> None:
    """``eval feature=torchvision feature.weights=DEFAULT`` offline: exit 2, one ``error:`` line naming the
    URL and the hub cache path, no traceback."""
    import contextlib
    import io
    import sys

    from lcdicd_zoo.cli import main

    monkeypatch.setenv("TORCH_HOME", str(tmp_path / "torch"))
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["lcdicd_zoo"])

    def offline(*args, **kwargs):
        raise urllib.error.URLError("no network")

    monkeypatch.setattr(torch.hub, "urlopen", offline)
    out = io.StringIO()
    args = ["eval", "data=synthetic_tiny", "methods=[lcdicd]", "feature=torchvision",
            "feature.weights=DEFAULT", "eval.progress=false"]  # fmt: skip
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out), pytest.raises(SystemExit) as exc:
        main(args)
    text = out.getvalue()
    lines = [ln for ln in text.splitlines() if ln.startswith("error: ")]
    assert exc.value.code == 2 and "Traceback" not in text and len(lines) == 1, text[-2000:]
    hub = tmp_path / "torch" / "hub" / "checkpoints" / "resnet18-f37072fd.pth"
    assert "https://download.pytorch.org/models/resnet18-f37072fd.pth" in lines[0] and str(hub) in lines[0]
