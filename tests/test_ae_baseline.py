"""The k-means clustered AE baseline: clustering, training, manifest round trip, LoC, detector."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import compose
from omegaconf import OmegaConf

from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.methods.base import PrepareContext, Query
from lcdicd_zoo.models.ae_baseline.clustering import fit_kmeans, nearest_centroid, session_groups, thumbnail
from lcdicd_zoo.models.ae_baseline.detector import AEBaselineDetector
from lcdicd_zoo.models.ae_baseline.lightning_model import ClusteredAEBaseline
from lcdicd_zoo.models.ae_baseline.train import find_or_train_ae_baseline, train_ae_baseline
from lcdicd_zoo.models.artefacts import read_manifest
from lcdicd_zoo.models.generic_ae.lightning_model import load_network

SMALL_NET = {"channels": [16, 8], "kernel_size": 3, "norm": "batch", "input_size": [32, 32]}


def _cfg(**over) -> dict:
    cfg = OmegaConf.to_container(compose("train").ae_baseline, resolve=True)
    cfg.update({"network": SMALL_NET, "batch_size": 8, "lr": 0.01, **over})
    return cfg


def _trainer(**over) -> dict:
    t = OmegaConf.to_container(compose("train").trainer, resolve=True)
    t.update({"enable_progress_bar": False, **over})
    return t


def test_kmeans_is_seeded_and_refuses_too_many_clusters() -> None:
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 0.1, (10, 4)), rng.normal(5, 0.1, (10, 4))]).astype(np.float32)
    l1, c1 = fit_kmeans(x, 2, seed=3)
    l2, c2 = fit_kmeans(x, 2, seed=3)
    assert np.array_equal(l1, l2) and np.array_equal(c1, c2)
    assert len(set(l1[:10])) == 1 and len(set(l1[10:])) == 1 and l1[0] != l1[10]  # the two blobs
    assert nearest_centroid(np.full(4, 5.0, np.float32), c1) == l1[10]
    with pytest.raises(ConfigError, match="ae_baseline.k=21 clusters but only 20 map images"):
        fit_kmeans(x, 21, seed=0)


def test_groups_and_thumbnail(tiny_benchmark) -> None:
    generic = session_groups(tiny_benchmark, "generic")
    seasonal = session_groups(tiny_benchmark, "season_specific")
    maps = sorted(r.id for r in tiny_benchmark.by_role("map"))
    assert generic == {"all": maps}
    assert sorted(i for ids in seasonal.values() for i in ids) == maps
    assert all(tiny_benchmark.image(i).session == s for s, ids in seasonal.items() for i in ids)
    t = thumbnail(np.full((72, 96, 3), 255, np.uint8), (12, 16))
    assert t.shape == (12 * 16 * 3,) and np.allclose(t, 1.0)
    with pytest.raises(ConfigError, match="variant"):
        session_groups(tiny_benchmark, "weekly")


@pytest.fixture(scope="module")
def trained(tiny_benchmark, tmp_path_factory):
    """k=2 generic AEs on the tiny map (small network, 25 epochs), exported to a private cache."""
    cache = tmp_path_factory.mktemp("cache")
    cfg = _cfg(k=2, cache_dir=str(cache), max_epochs=25)
    folder = train_ae_baseline(tiny_benchmark, cfg, _trainer(), 0, tmp_path_factory.mktemp("run"))
    return cfg, folder


def test_manifest_round_trip(tiny_benchmark, trained) -> None:
    cfg, folder = trained
    manifest = read_manifest(folder)
    (group,) = manifest["groups"]
    maps = sorted(r.id for r in tiny_benchmark.by_role("map"))
    assert sorted(int(i) for i in group["members"]) == maps and sum(group["sizes"]) == len(maps)
    assert manifest["key"]["k"] == 2 and manifest["descriptor"] == cfg["descriptor"]
    model = ClusteredAEBaseline.from_folder(folder)
    assert len(model.net) == 2 and model.ae_of_image == {int(i): c for i, c in group["members"].items()}
    x = torch.rand(3, 3, 32, 32)
    direct = load_network(folder / group["weights"][1])
    with torch.no_grad():
        torch.testing.assert_close(
            model.net.reconstruct(x, torch.tensor([1, 1, 1])), direct(x).reconstruction
        )
        # the error map is the channel-wise L2 norm of the residual, computed by hand here
        expected = ((x - direct(x).reconstruction) ** 2).sum(dim=1).sqrt()
        torch.testing.assert_close(
            model.predict_step({"image": x, "ae_index": torch.tensor([1, 1, 1])}), expected
        )


def test_pasted_object_raises_loc_inside_it(tiny_benchmark, trained) -> None:
    """A map image reconstructs better than the same image with a pasted magenta/green checkerboard."""
    _, folder = trained
    model = ClusteredAEBaseline.from_folder(folder)
    ref = sorted(tiny_benchmark.by_role("map"), key=lambda r: r.id)[0]
    img = torch.from_numpy(tiny_benchmark.load_image(ref)).permute(2, 0, 1).float() / 255
    pasted = img.clone()
    checker = (torch.arange(24)[:, None] // 3 + torch.arange(30)[None, :] // 3) % 2
    pasted[:, 30:54, 40:70] = torch.stack([checker.float(), 1 - checker.float(), checker.float()])
    ae = model.ae_of_image[ref.id]
    clean, dirty = model.loc(img, ae), model.loc(pasted, ae)
    assert clean.shape == (ref.height, ref.width)
    assert float(dirty[30:54, 40:70].mean()) > 1.5 * float(clean[30:54, 40:70].mean())


def _query(bench, qid: int, gt: bool) -> Query:
    rec = bench.image(qid)
    img = torch.from_numpy(bench.load_image(rec)).permute(2, 0, 1).float() / 255
    return Query(rec, img, torch.tensor([bench.reference_of(qid)]), bench.reference_of(qid) if gt else None)


def test_detector_selection_rules(tiny_benchmark, trained) -> None:
    cfg, folder = trained
    det = AEBaselineDetector(cfg, _trainer(), selection="gt_reference")
    det.prepare(tiny_benchmark, PrepareContext(train_missing=False))
    qid = sorted(r.id for r in tiny_benchmark.by_role("query"))[0]
    pred = det.predict(_query(tiny_benchmark, qid, gt=True))
    rec = tiny_benchmark.image(qid)
    assert pred.loc.shape == (rec.height, rec.width) and bool(torch.isfinite(pred.loc).all())
    assert (
        det._ae_index(_query(tiny_benchmark, qid, True))
        == det.model.ae_of_image[tiny_benchmark.reference_of(qid)]
    )
    with pytest.raises(ConfigError, match="needs the GT reference"):
        det.predict(_query(tiny_benchmark, qid, gt=False))
    auto = AEBaselineDetector(cfg, _trainer(), selection="auto")
    auto.prepare(tiny_benchmark, PrepareContext(train_missing=False))
    assert auto.predict(_query(tiny_benchmark, qid, gt=False)).loc.shape == (rec.height, rec.width)


def test_missing_model_names_the_train_command(tiny_benchmark, tmp_path: Path) -> None:
    cfg = _cfg(k=3, cache_dir=str(tmp_path))
    with pytest.raises(UserError, match=r"python -m lcdicd_zoo train model=ae_baseline ae_baseline.k=3"):
        find_or_train_ae_baseline(tiny_benchmark, cfg, _trainer(), 0, train_missing=False, work_dir=tmp_path)


def test_train_command_fast_dev_run_of_both_models(tmp_path: Path, monkeypatch) -> None:
    from lcdicd_zoo.commands.train import run

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    for model in ("generic_ae", "ae_baseline"):
        cfg = compose(
            "train",
            [
                f"model={model}",
                "data=synthetic_tiny",
                "trainer.fast_dev_run=true",
                "ae_baseline.k=2",
                "generic_ae.network.input_size=[32,32]",
                "ae_baseline.network.input_size=[32,32]",
                f"output_dir={tmp_path / model}",
                "trainer.enable_progress_bar=false",
            ],
        )
        result = run(cfg)
        assert result["model"] == model and result["exported_to"] is None
    assert not (tmp_path / "cache" / "models").exists()  # smoke runs leave no model behind


def test_given_checkpoints_that_do_not_exist_are_clear_errors(tiny_benchmark, tmp_path: Path) -> None:
    from lcdicd_zoo.models.generic_ae.train import find_or_train_generic_ae

    cfg = _cfg(checkpoint_dir=str(tmp_path / "nowhere"))
    with pytest.raises(UserError, match=r"ae_baseline.checkpoint_dir=.*nowhere: no manifest.json there"):
        find_or_train_ae_baseline(tiny_benchmark, cfg, _trainer(), 0, train_missing=True, work_dir=tmp_path)
    ae_cfg = OmegaConf.to_container(compose("train").generic_ae, resolve=True)
    ae_cfg["checkpoint"] = str(tmp_path / "model.pt")
    with pytest.raises(UserError, match=r"generic_ae.checkpoint=.*model.pt: no such file"):
        find_or_train_generic_ae(tiny_benchmark, ae_cfg, _trainer(), 0, train_missing=True, work_dir=tmp_path)
