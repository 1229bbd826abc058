"""``feature=place_net``: the (place, box) labels by hand, the crops, a real fit through the Trainer
(deterministic), the feature's shape and norm, the cache and ``checkpoint`` round trip, the commands."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from helpers import compose
from hydra.utils import instantiate
from omegaconf import OmegaConf

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.tensors import crop_boxes, to_tensor
from lcdicd_zoo.features.place_net import PlaceNetFeature
from lcdicd_zoo.models.place_net.crops import PlaceCrops, pair_groups, part_labels, place_groups
from lcdicd_zoo.models.place_net.torch_model import PlaceNet
from lcdicd_zoo.models.place_net.trainable import PlaceNetTrainable
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.training import find_or_fit

#: a small network and a short fit, so the tests stay fast on the tiny preset
SMALL = [
    "place_net.max_epochs=1",
    "place_net.batch_classes=4",
    "place_net.module.net.channels=[8,16]",
    "place_net.module.net.input_size=[32,32]",
    "place_net.module.net.dim=16",
]
TRAINER = {"accelerator": "cpu", "devices": 1, "deterministic": True, "enable_progress_bar": False,
           "enable_model_summary": False, "num_sanity_val_steps": 0, "log_every_n_steps": 1}  # fmt: skip


def _trainable(*overrides: str) -> PlaceNetTrainable:
    cfg = compose("eval", ["data=synthetic_tiny", "feature=place_net", *SMALL, *overrides])
    return instantiate(cfg.place_net)


def _ctx(cache: Path, seed: int = 0, **kw) -> RunContext:
    return RunContext(
        cache_dir=str(cache),
        seed=seed,
        trainer=dict(TRAINER),
        work_dir=cache / "work",
        fit_or_load=find_or_fit,
        **kw,
    )


def test_labels_by_hand() -> None:
    """The docstring's case: places (7, 3, 7, 3), two boxes -> ranks 3 -> 0, 7 -> 1; positives share a
    class (same place, same box, the other session), everything else is a negative."""
    labels = part_labels([7, 3, 7, 3], 2)
    assert labels.tolist() == [[2, 3], [0, 1], [2, 3], [0, 1]]
    same = labels.flatten()[:, None] == labels.flatten()[None, :]
    # (image 0, box 0) is flat index 0: positive with (image 2, box 0) = index 4 only (besides itself)
    assert same[0].nonzero().flatten().tolist() == [0, 4]
    assert not same[0, 1] and not same[0, 2]  # another box of the same image; another place


def test_crops_are_the_proposal_boxes_of_each_place(tiny_benchmark) -> None:
    """Without augmentation item (place rank r, box j) is every image of that place at grid5's box j,
    labelled r * 6 + j; the tiny preset has 3 train places of 4 sessions."""
    data = PlaceCrops(tiny_benchmark, Grid5Proposals(), (32, 32), augment=None)
    assert data.n_boxes == 6 and len(data) == 3 * 6 and len(data.images) == 12
    item = data[1 * 6 + 2]
    assert item["crops"].shape == (4, 3, 32, 32) and item["labels"].tolist() == [8] * 4
    records = sorted((r for r in tiny_benchmark.by_role("train")), key=lambda r: r.id)
    place = sorted({r.place for r in records})[1]
    images = torch.stack([to_tensor(tiny_benchmark.load_image(r.id)) for r in records if r.place == place])
    box = Grid5Proposals()(images.shape[-1], images.shape[-2])[2:3]
    torch.testing.assert_close(item["crops"], crop_boxes(images, box, (32, 32)))
    torch.manual_seed(0)
    jittered = PlaceCrops(tiny_benchmark, Grid5Proposals(), (32, 32), _trainable().augment)[8]["crops"]
    assert jittered.shape == (4, 3, 32, 32) and not torch.equal(jittered, item["crops"])
    assert 0 <= float(jittered.min()) and float(jittered.max()) <= 1


def test_pair_groups_by_hand() -> None:
    """The docstring's case: pairs (2, 1), (4, 3), (3, 5) -> groups [1, 2] and [3, 4, 5]."""
    from types import SimpleNamespace

    pairs = [SimpleNamespace(query_id=q, reference_id=r) for q, r in ((2, 1), (4, 3), (3, 5))]
    assert pair_groups(SimpleNamespace(train_pairs=pairs)) == [[1, 2], [3, 4, 5]]


def test_the_places_come_from_the_train_images_where_they_repeat(tiny_benchmark) -> None:
    """The tiny preset's train images have places that repeat (3 places x 4 sessions): those are used,
    not its train pairs (so nothing changes for the synthetic benchmarks)."""
    records, place, source = place_groups(tiny_benchmark)
    assert source == "places" and len(records) == 12
    assert all(place[r.id] == r.place for r in records)


def test_crops_of_a_converted_folder_come_from_its_train_pairs(real_pairs: Path) -> None:
    """The issue-25 fixture: its train images have no place, its 5 train pairs are disjoint, so each
    pair is one place of two images (its t0 and t1): 5 places x 6 grid5 boxes, each item two crops of
    one label; the two crops of item (place 0, box 0) are the pair's full images."""
    from lcdicd_zoo.data.format_v1 import load_benchmark

    bench = load_benchmark(real_pairs)
    assert not [r for r in bench.by_role("train") if r.place is not None] and len(bench.train_pairs) == 5
    data = PlaceCrops(bench, Grid5Proposals(), (32, 32), augment=None)
    assert data.source == "train_pairs" and len(data) == 5 * 6 and len(data.images) == 10
    first = min(bench.train_pairs, key=lambda t: min(t.query_id, t.reference_id))
    assert sorted(data.members[0]) == [0, 1]  # the two lowest ids: the first pair's images
    assert sorted([data.labels[i, 0].item() for i in data.members[0]]) == [0, 0]
    item = data[0]
    assert item["crops"].shape == (2, 3, 32, 32) and item["labels"].tolist() == [0, 0]
    ids = sorted((first.query_id, first.reference_id))
    full = torch.stack([to_tensor(bench.load_image(i)) for i in ids])
    box = Grid5Proposals()(full.shape[-1], full.shape[-2])[0:1]
    torch.testing.assert_close(item["crops"], crop_boxes(full, box, (32, 32)))


def test_no_repeated_place_and_no_train_pair_is_refused(small_benchmark: Path) -> None:
    """The small folder: one train image (place 9), no train pairs: refused in one line, naming what
    it found, by check_data (before any work)."""
    from lcdicd_zoo.data.format_v1 import load_benchmark
    from lcdicd_zoo.errors import UserError

    bench = load_benchmark(small_benchmark)
    with pytest.raises(UserError, match=r"place_net needs .* found 1 train places, 0 train pairs"):
        _trainable().check_data(bench)


def test_the_network_gives_unit_vectors() -> None:
    net = PlaceNet(channels=[8, 16], dim=16, input_size=[32, 32], pool="gem").eval()
    out = net(torch.rand(5, 3, 32, 32))
    assert out.shape == (5, 16)
    torch.testing.assert_close(out.norm(dim=1), torch.ones(5))
    flat = PlaceNet(channels=[8, 16], dim=16, input_size=[32, 32], pool="flatten").eval()
    assert flat(torch.rand(2, 3, 32, 32)).shape == (2, 16)
    with pytest.raises(ValueError, match="divisible"):
        PlaceNet(channels=[8, 16], input_size=[30, 32])


def test_a_fit_is_deterministic_and_cached(tiny_benchmark, tmp_path: Path, monkeypatch) -> None:
    """A real fit through the Trainer (18 classes / 4 per batch = 5 steps); the same seed in a fresh
    cache gives the same weights, another seed others; a second prepare finds the entry (no fit);
    ``place_net.checkpoint`` = that folder gives the same features without the cache."""
    first = PlaceNetFeature(_trainable())
    first.prepare(tiny_benchmark, _ctx(tmp_path / "a"))
    entries = sorted((tmp_path / "a" / "models" / "place_net").glob("*/manifest.json"))
    assert len(entries) == 1
    manifest = json.loads(entries[0].read_text())
    assert manifest["classes"] == 18 and manifest["train_images"] == 12 and manifest["feature_dim"] == 16
    crops = torch.rand(7, 3, 32, 32)
    out = first(crops)
    assert out.shape == (7, 16) and out.dtype == torch.float32
    torch.testing.assert_close(out.norm(dim=1), torch.ones(7))

    again = PlaceNetFeature(_trainable())
    again.prepare(tiny_benchmark, _ctx(tmp_path / "b"))  # a fresh cache: fitted again, same seed
    assert again.fingerprint() == first.fingerprint()
    for (k, v), w in zip(first.net.state_dict().items(), again.net.state_dict().values(), strict=True):
        assert torch.equal(v, w), k
    other = PlaceNetFeature(_trainable())
    other.prepare(tiny_benchmark, _ctx(tmp_path / "c", seed=1))
    assert other.fingerprint() != first.fingerprint()

    def refuse(*args, **kwargs):
        raise AssertionError("fitted again")

    monkeypatch.setattr(PlaceNetTrainable, "fit", refuse)
    cached = PlaceNetFeature(_trainable())
    cached.prepare(tiny_benchmark, _ctx(tmp_path / "a", train_missing=False))
    assert torch.equal(cached(crops), out)
    given = PlaceNetFeature(_trainable(f"place_net.checkpoint={entries[0].parent}"))
    given.prepare(tiny_benchmark, _ctx(tmp_path / "empty", train_missing=False))
    assert torch.equal(given(crops), out) and not (tmp_path / "empty" / "models").exists()


def test_the_key_follows_the_config() -> None:
    """The proposal, the augmentation and the network are in the cache key; num_workers is not."""
    ctx = RunContext()
    base = _trainable().key(None, ctx)
    assert _trainable("proposal=dense").key(None, ctx) != base
    assert _trainable("place_net.augment=null").key(None, ctx) != base
    assert _trainable("place_net.module.net.dim=8").key(None, ctx) != base
    assert _trainable("place_net.num_workers=2").key(None, ctx) == base


def test_fast_dev_run_exports_nothing(tiny_benchmark, tmp_path: Path) -> None:
    from lcdicd_zoo.training import fit_and_publish

    ctx = RunContext(cache_dir=str(tmp_path), trainer={**TRAINER, "fast_dev_run": True})
    assert fit_and_publish(_trainable(), tiny_benchmark, ctx, tmp_path / "run") is None
    assert not (tmp_path / "models").exists()


def test_the_configs_compose_and_are_checked() -> None:
    from lcdicd_zoo.errors import ConfigError
    from lcdicd_zoo.schema import validate

    cfg = compose("eval", ["feature=place_net"])
    feat = instantiate(cfg.feature)
    assert isinstance(feat, PlaceNetFeature) and feat.dim == 128 and feat.input_size == (64, 64)
    assert OmegaConf.to_container(cfg.place_net.proposal) == OmegaConf.to_container(cfg.proposal)
    validate("eval", cfg)
    train = compose("train", ["model=place_net", "proposal=dense"])
    validate("train", train, model="place_net")
    assert train.place_net.proposal._target_.endswith("DenseProposals")
    with pytest.raises(ConfigError, match="place_net.module.net.input_size"):
        validate("eval", compose("eval", ["place_net.module.net.input_size=[60,64]"]))
    with pytest.raises(ConfigError, match="place_net.nope: unknown key"):
        validate("eval", compose("eval", ["+place_net.nope=1"]))


def test_place_net_learns_from_detector_boxes(tmp_path: Path, monkeypatch) -> None:
    """feature=place_net with proposal=detector: place_net's crops are the detector's boxes, so its
    fit prepares the detector first (trains proposal_net into the cache); it failed with "prepare()
    first" before. One cached entry of each network."""
    from lcdicd_zoo.commands.eval import run as run_eval

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    tiny_detector = ["proposal=detector", "proposal_net.max_epochs=1", "proposal_net.batch_size=4",
                     "proposal_net.module.net.channels=[8,8]", "proposal_net.module.net.head_channels=8",
                     "proposal_net.module.net.input_size=[32,48]"]  # fmt: skip
    cfg = compose("eval", ["data=synthetic_tiny", "eval.db_size=all", "eval.max_queries=2",
                           "eval.n_overlays=0", "eval.progress=false", "trainer.enable_progress_bar=false",
                           "methods=[lcdicd]", "feature=place_net", *SMALL, *tiny_detector,
                           f"output_dir={tmp_path / 'run'}"])  # fmt: skip
    m = run_eval(cfg)["methods"]["lcdicd"]
    assert m["topx"]["n_queries"] == 2
    for model in ("place_net", "proposal_net"):
        assert len(list((tmp_path / "cache" / "models" / model).glob("*/manifest.json"))) == 1, model


@pytest.mark.parametrize("setting", ["simultaneous", "gt_viewpoint"])
def test_lcdicd_runs_with_feature_place_net(setting: str, tmp_path: Path, monkeypatch) -> None:
    """The method smoke test's run (tests/test_methods_smoke.py) with feature=place_net."""
    from lcdicd_zoo.commands.eval import run as run_eval

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    cfg = compose("eval", ["data=synthetic_tiny", "eval.db_size=all", "eval.max_queries=4",
                           "eval.n_overlays=0", "eval.progress=false", "trainer.enable_progress_bar=false",
                           "methods=[lcdicd]", "feature=place_net", *SMALL, f"eval.setting={setting}",
                           f"output_dir={tmp_path / 'run'}"])  # fmt: skip
    m = run_eval(cfg)["methods"]["lcdicd"]
    assert m["topx"]["n_queries"] == 4 and 0 <= m["pixels"]["auroc"] <= 1
    assert (m["lcd"] is not None) == (setting == "simultaneous")
    assert len(list((tmp_path / "cache" / "models" / "place_net").glob("*/model.pt"))) == 1
