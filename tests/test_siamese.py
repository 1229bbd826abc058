"""The siamese change networks: shapes, the paper's sizes, the loss and the sampling by hand, the
augmentation's geometry, loading and its refusals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.errors import UserError
from lcdicd_zoo.models.siamese.data import (
    PairAugment,
    augment_pair,
    pair_weights,
    random_homography,
    resize_mask,
    warp_image,
)
from lcdicd_zoo.models.siamese.loss import ChangeLoss
from lcdicd_zoo.models.siamese.torch_model import FCSiam, SiameseResNet

MODELS = ("fc_siam_diff", "fc_siam_conc", "siam_resnet")


def test_fc_siam_has_the_papers_parameter_counts() -> None:
    """Daudt et al. 2018, Table 1: FC-Siam-conc 1.55 M and FC-Siam-diff 1.35 M parameters."""
    count = {f: sum(p.numel() for p in FCSiam(f).parameters()) for f in ("diff", "conc")}
    assert round(count["diff"] / 1e6, 2) == 1.35 and round(count["conc"] / 1e6, 2) == 1.55


@pytest.mark.parametrize(
    "net", [FCSiam("diff"), FCSiam("conc"), SiameseResNet("diff", 2), SiameseResNet("conc", 3)]
)
@pytest.mark.parametrize("size", [(48, 64), (37, 53)])
def test_every_network_maps_a_pair_to_logits_in_query_pixels(
    net: torch.nn.Module, size: tuple[int, int]
) -> None:
    torch.manual_seed(0)
    out = net.eval()(torch.rand(2, 3, *size), torch.rand(2, 3, *size))
    assert out.shape == (2, 1, *size) and torch.isfinite(out).all()


@pytest.mark.parametrize("net", [FCSiam("diff"), FCSiam("conc"), SiameseResNet("diff", 2)])
def test_both_images_reach_the_logits_through_the_shared_encoder(net: torch.nn.Module) -> None:
    """A gradient reaches each input image (both streams feed the decoder)."""
    torch.manual_seed(0)
    ref, qry = torch.rand(1, 3, 32, 32, requires_grad=True), torch.rand(1, 3, 32, 32, requires_grad=True)
    net.eval()(ref, qry).sum().backward()
    assert float(ref.grad.abs().sum()) > 0 and float(qry.grad.abs().sum()) > 0


def test_the_loss_by_hand() -> None:
    """logits 0 (p = 1/2) on a 2-pixel mask (1, 0): BCE = ln 2 per pixel; Dice (eps = 1) =
    1 - (2 * 0.5 + 1) / (1 + 1 + 1) = 1/3. Focal gamma = 2: (1 - 1/2)^2 ln 2 = ln 2 / 4."""
    logits, mask = torch.zeros(1, 1, 1, 2), torch.tensor([[[[1.0, 0.0]]]])
    assert math.isclose(float(ChangeLoss(1, 0)(logits, mask)), math.log(2), rel_tol=1e-6)
    assert math.isclose(float(ChangeLoss(0, 1)(logits, mask)), 1 / 3, rel_tol=1e-6)
    assert math.isclose(float(ChangeLoss(1, 0, gamma=2)(logits, mask)), math.log(2) / 4, rel_tol=1e-6)
    assert math.isclose(float(ChangeLoss(1, 1)(logits, mask)), math.log(2) + 1 / 3, rel_tol=1e-6)
    with pytest.raises(ValueError):
        ChangeLoss(0, 0)


def test_pair_weights_by_hand() -> None:
    """1 unchanged, 3 changed; share 0.25 -> all 0.25; share 0.5 -> unchanged 0.5, changed 1/6 each;
    only changed pairs -> uniform."""
    has = torch.tensor([False, True, True, True])
    assert torch.allclose(pair_weights(has, 0.25), torch.full((4,), 0.25, dtype=torch.float64))
    assert torch.allclose(
        pair_weights(has, 0.5), torch.tensor([0.5, 1 / 6, 1 / 6, 1 / 6], dtype=torch.float64)
    )
    assert torch.allclose(
        pair_weights(torch.ones(3, dtype=torch.bool), 0.5), torch.full((3,), 1 / 3, dtype=torch.float64)
    )


def test_warp_is_exact_for_the_identity_and_a_shift() -> None:
    """The identity samples every pixel at itself; H = translation by +1 in x samples x + 1 (the last
    column repeats: replicated border). Naive reference: explicit indexing."""
    torch.manual_seed(0)
    img = torch.rand(3, 5, 7)
    assert torch.allclose(warp_image(img, np.eye(3)), img, atol=1e-6)
    shift = np.array([[1, 0, 1], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    expected = img[:, :, [min(x + 1, 6) for x in range(7)]]
    assert torch.allclose(warp_image(img, shift), expected, atol=1e-5)


def test_augmentation_keeps_the_mask_in_query_pixels_and_flips_all_three_together() -> None:
    torch.manual_seed(3)
    h, w = 8, 10
    mask = torch.zeros(1, h, w)
    mask[..., 2] = 1  # column 2 changed
    aug = PairAugment(brightness=0, contrast=0, saturation=0, flip=1.0, warp=0)
    ref, qry = torch.rand(3, h, w), torch.rand(3, h, w)
    r2, q2, m2 = augment_pair(ref, qry, mask, aug)
    assert torch.equal(m2[..., w - 1 - 2], torch.ones(1, h)) and torch.allclose(q2, qry.flip(-1))
    corners = random_homography(h, w, 0.1)
    assert corners.shape == (3, 3)


def test_mask_resize_by_area() -> None:
    """A 4x4 mask with its top-left 2x2 changed, to 2x2: only the top-left pixel (area 1) is changed;
    a 4x4 mask with one changed pixel (area 1/4 of a 2x2 cell) is unchanged after resizing."""
    m = np.zeros((4, 4), bool)
    m[:2, :2] = True
    assert resize_mask(m, (2, 2)).tolist() == [[[1.0, 0.0], [0.0, 0.0]]]
    one = np.zeros((4, 4), bool)
    one[0, 0] = True
    assert resize_mask(one, (2, 2)).sum() == 0


@pytest.mark.parametrize("name", MODELS)
def test_each_config_builds_its_network_and_loads_its_own_file_only(name: str, tmp_path: Path) -> None:
    cfg = compose("eval", [])
    model = instantiate(cfg[name])
    torch.manual_seed(0)
    net = model.build_net()
    path = tmp_path / "model.pt"
    torch.save({"state_dict": net.state_dict()}, path)
    loaded = model.load_file(path, str(path))
    assert all(
        torch.equal(a, b)
        for a, b in zip(net.state_dict().values(), loaded.state_dict().values(), strict=True)
    )
    other = "siam_resnet" if name != "siam_resnet" else "fc_siam_diff"
    torch.save({"state_dict": instantiate(cfg[other]).build_net().state_dict()}, tmp_path / "other.pt")
    with pytest.raises(UserError, match=rf"other.pt: does not fit {name}.module.net"):
        model.load_file(tmp_path / "other.pt", str(tmp_path / "other.pt"))


def test_siam_resnet_takes_a_local_resnet18_state_dict_and_refuses_another(tmp_path: Path) -> None:
    import torchvision

    torch.manual_seed(5)
    resnet = torchvision.models.resnet18(weights=None)
    torch.save(resnet.state_dict(), tmp_path / "r18.pt")
    net = SiameseResNet(weights=str(tmp_path / "r18.pt"))
    assert torch.equal(net.stem[0].weight, resnet.conv1.weight)
    assert torch.equal(net.stages[0][0].conv1.weight, resnet.layer1[0].conv1.weight)
    torch.save(FCSiam().state_dict(), tmp_path / "fc.pt")
    with pytest.raises(UserError, match=r"module.net.weights=.*fc.pt: not a resnet18 state dict"):
        SiameseResNet(weights=str(tmp_path / "fc.pt"))
    with pytest.raises(UserError, match=r"module.net.weights=.*missing.pt: no such file"):
        SiameseResNet(weights=str(tmp_path / "missing.pt"))


def test_train_then_predict_on_a_plain_folder_with_the_exported_network(tmp_path: Path, monkeypatch) -> None:
    """``train model=fc_siam_diff`` on the tiny preset; ``predict`` on a map folder (no train pairs)
    with ``fc_siam_diff.checkpoint=`` gives a map per query at its size; without it, one line saying
    what the data lacks, and ``train`` on that folder refuses before it writes its run folder."""
    import cv2
    from hydra.core.hydra_config import HydraConfig

    from lcdicd_zoo.commands.predict import run as run_predict
    from lcdicd_zoo.commands.train import run as run_train

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    small = [
        "fc_siam_diff.max_epochs=1",
        "fc_siam_diff.input_size=[32,48]",
        "trainer.enable_progress_bar=false",
    ]
    cfg = compose(
        "train",
        ["model=fc_siam_diff", "data=synthetic_tiny", *small, f"output_dir={tmp_path / 't'}"],
        return_hydra_config=True,
    )
    HydraConfig().set_config(cfg)
    folder = run_train(cfg)["exported_to"]
    rng = np.random.default_rng(0)
    for d, n in (("map", 3), ("q", 2)):
        (tmp_path / d).mkdir()
        for i in range(n):
            cv2.imwrite(str(tmp_path / d / f"{d}{i}.png"), rng.integers(0, 256, (24, 32, 3), dtype=np.uint8))
    base = [
        f"query={tmp_path / 'q'}",
        f"map={tmp_path / 'map'}",
        "method=fc_siam_diff",
        "eval.progress=false",
        "generic_ae.max_epochs=1",
        *small,
    ]
    run_predict(
        compose("predict", [*base, f"fc_siam_diff.checkpoint={folder}", f"output_dir={tmp_path / 'p'}"])
    )
    assert [np.load(tmp_path / "p" / f"q{i}" / "loc.npy").shape for i in range(2)] == [(24, 32), (24, 32)]
    with pytest.raises(UserError, match="no train pairs .* for fc_siam_diff to learn from"):
        run_predict(compose("predict", [*base, f"output_dir={tmp_path / 'p2'}"]))
    cfg = compose(
        "train",
        [
            "model=fc_siam_diff",
            "data=folder",
            f"data.root={tmp_path / 'p' / 'map_benchmark'}",
            *small,
            f"output_dir={tmp_path / 't2'}",
        ],
        return_hydra_config=True,
    )
    HydraConfig().set_config(cfg)
    with pytest.raises(UserError, match="no train pairs"):
        run_train(cfg)
    assert not (tmp_path / "t2").exists()
