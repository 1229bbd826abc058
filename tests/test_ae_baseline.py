"""The k-means clustered AE baseline: clustering, training, manifest round trip, LoC, detector."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import compose
from hydra.errors import InstantiationException
from hydra.utils import instantiate

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.detector import Query
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.models.ae_baseline.clustering import fit_kmeans, nearest_centroid, session_groups, thumbnail
from lcdicd_zoo.models.ae_baseline.detector import AEBaselineDetector
from lcdicd_zoo.models.ae_baseline.trainable import AEBaselineTrainable, ClusteredAEs
from lcdicd_zoo.models.generic_ae.weights import load_network
from lcdicd_zoo.store import read_manifest
from lcdicd_zoo.training import cache_entry, find_or_fit, fit_and_publish

SMALL = [
    "ae_baseline.module.net.channels=[16,8]",
    "ae_baseline.module.net.input_size=[32,32]",
    "ae_baseline.batch_size=8",
    "ae_baseline.module.optimizer.lr=0.01",
]


def small_model(*overrides: str) -> AEBaselineTrainable:
    """The shipped ae_baseline config with a 2-stage 32x32 AE per cluster (eval's construction path)."""
    return instantiate(compose("train", ["model=ae_baseline", *SMALL, *overrides]).ae_baseline)


def context(cache: Path, **trainer: object) -> RunContext:
    t = to_plain(compose("train").trainer)
    t.update({"enable_progress_bar": False, **trainer})
    return RunContext(trainer=t, cache_dir=str(cache), work_dir=cache.parent / "work")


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
    model, ctx = (
        small_model(
            "ae_baseline.k=2",
            "ae_baseline.budget.kind=epochs",
            "ae_baseline.budget.epochs=25",
            "ae_baseline.init=scratch",
        ),
        context(cache),
    )
    folder = fit_and_publish(model, tiny_benchmark, ctx, tmp_path_factory.mktemp("run"))
    return model, ctx, folder


def test_manifest_round_trip(tiny_benchmark, trained) -> None:
    model, _, folder = trained
    manifest = read_manifest(folder)
    (group,) = manifest["groups"]
    maps = sorted(r.id for r in tiny_benchmark.by_role("map"))
    assert sorted(int(i) for i in group["members"]) == maps and sum(group["sizes"]) == len(maps)
    assert manifest["key"]["k"] == 2 and manifest["descriptor"] == model.descriptor
    aes = ClusteredAEs(folder)
    assert len(aes.net) == 2 and aes.ae_of_image == {int(i): c for i, c in group["members"].items()}
    x = torch.rand(3, 3, 32, 32)
    direct = load_network(folder / group["weights"][1])
    with torch.no_grad():
        torch.testing.assert_close(aes.net.reconstruct(x, torch.tensor([1, 1, 1])), direct(x).reconstruction)
        # the error map is the channel-wise L2 norm of the residual, computed by hand here
        expected = ((x - direct(x).reconstruction) ** 2).sum(dim=1).sqrt()
        torch.testing.assert_close(aes.net(x, torch.tensor([1, 1, 1])), expected)


def test_pasted_object_raises_loc_inside_it(tiny_benchmark, trained) -> None:
    """A map image reconstructs better than the same image with a pasted magenta/green checkerboard."""
    _, _, folder = trained
    aes = ClusteredAEs(folder)
    ref = sorted(tiny_benchmark.by_role("map"), key=lambda r: r.id)[0]
    img = torch.from_numpy(tiny_benchmark.load_image(ref)).permute(2, 0, 1).float() / 255
    pasted = img.clone()
    checker = (torch.arange(24)[:, None] // 3 + torch.arange(30)[None, :] // 3) % 2
    pasted[:, 30:54, 40:70] = torch.stack([checker.float(), 1 - checker.float(), checker.float()])
    ae = aes.ae_of_image[ref.id]
    clean, dirty = aes.net.loc(img, ae), aes.net.loc(pasted, ae)
    assert clean.shape == (ref.height, ref.width)
    assert float(dirty[30:54, 40:70].mean()) > 1.5 * float(clean[30:54, 40:70].mean())


def _query(bench, qid: int, gt: bool) -> Query:
    rec = bench.image(qid)
    img = torch.from_numpy(bench.load_image(rec)).permute(2, 0, 1).float() / 255
    return Query(rec, img, torch.tensor([bench.reference_of(qid)]), bench.reference_of(qid) if gt else None)


def test_detector_selection_rules(tiny_benchmark, trained) -> None:
    model, ctx, _ = trained
    ctx = replace(ctx, train_missing=False)  # eval finds what train published
    det = AEBaselineDetector(model, selection="gt_reference")
    det.prepare(tiny_benchmark, ctx)
    qid = sorted(r.id for r in tiny_benchmark.by_role("query"))[0]
    pred = det.predict(_query(tiny_benchmark, qid, gt=True))
    rec = tiny_benchmark.image(qid)
    assert pred.loc.shape == (rec.height, rec.width) and bool(torch.isfinite(pred.loc).all())
    assert (
        det.ae_index(_query(tiny_benchmark, qid, True))
        == det.aes.ae_of_image[tiny_benchmark.reference_of(qid)]
    )
    with pytest.raises(ConfigError, match="needs the GT reference"):
        det.predict(_query(tiny_benchmark, qid, gt=False))
    auto = AEBaselineDetector(model, selection="auto")
    auto.prepare(tiny_benchmark, ctx)
    assert auto.predict(_query(tiny_benchmark, qid, gt=False)).loc.shape == (rec.height, rec.width)


def test_nearest_centroid_over_every_group_matches_a_naive_search(tiny_benchmark, trained) -> None:
    """nearest_centroid on the stacked centroids = the best (group, cluster) found group by group."""
    _, _, folder = trained
    aes = ClusteredAEs(folder)
    rng = np.random.default_rng(0)
    for _ in range(20):
        d = rng.random(aes.centroids.shape[1], dtype=np.float32)
        best, best_d = -1, np.inf
        for g in aes.manifest["groups"]:  # the naive reference: one group at a time, strict improvement
            for c, centre in enumerate(np.asarray(g["centroids"], dtype=np.float32)):
                dist = float(((centre - d) ** 2).sum())
                if dist < best_d:
                    best, best_d = g["offset"] + c, dist
        assert nearest_centroid(d, aes.centroids) == best


def test_missing_model_names_the_train_command(tiny_benchmark, tmp_path: Path) -> None:
    ctx = replace(context(tmp_path / "cache"), train_missing=False)
    with pytest.raises(UserError, match=r"python -m lcdicd_zoo train model=ae_baseline` with the same data"):
        find_or_fit(small_model("ae_baseline.k=3"), tiny_benchmark, ctx)


def test_descriptor_model_is_part_of_the_key(tiny_benchmark, tmp_path: Path) -> None:
    """With descriptor.kind=generic_ae the key holds the generic AE's own cache key, so a change of
    the generic AE's config retrains the baseline; with thumbnails it holds nothing of it."""
    ctx = context(tmp_path / "cache")
    thumb = cache_entry(small_model(), tiny_benchmark, ctx)
    assert thumb.payload["descriptor_model"] is None
    assert cache_entry(small_model("generic_ae.max_epochs=3"), tiny_benchmark, ctx).folder == thumb.folder
    ae = cache_entry(small_model("ae_baseline.descriptor.kind=generic_ae"), tiny_benchmark, ctx)
    ae3 = cache_entry(
        small_model("ae_baseline.descriptor.kind=generic_ae", "generic_ae.max_epochs=3"), tiny_benchmark, ctx
    )
    assert len({thumb.folder, ae.folder, ae3.folder}) == 3
    with pytest.raises(InstantiationException, match="descriptor.kind must be one of"):
        small_model("ae_baseline.descriptor.kind=sift")


def test_train_command_fast_dev_run_of_both_models(tmp_path: Path, monkeypatch) -> None:
    from hydra.core.hydra_config import HydraConfig

    from lcdicd_zoo.commands.train import run

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    for model in ("generic_ae", "ae_baseline"):
        cfg = compose(
            "train",
            [
                f"model={model}",
                "data=synthetic_tiny",
                "trainer.fast_dev_run=true",
                "generic_ae.module.net.input_size=[32,32]",
                *(
                    ["ae_baseline.k=2", "ae_baseline.module.net.input_size=[32,32]"]
                    if model == "ae_baseline"
                    else []
                ),
                f"output_dir={tmp_path / model}",
                "trainer.enable_progress_bar=false",
            ],
            return_hydra_config=True,
        )
        HydraConfig().set_config(cfg)
        result = run(cfg)
        assert result["model"] == model and result["exported_to"] is None
    assert not (tmp_path / "cache" / "models").exists()  # smoke runs leave no model behind
