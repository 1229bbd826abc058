# ruff: noqa: E501 - the tables of cases read best one case per line
"""The online SLAM map (lcdicd_zoo.online): a query equals the offline detector's predict on the same
map; add/query_and_add grow it; save/load round-trips and refuses another config; the README example runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import torch

from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.online import FrameError, MapError, SLAMMap, as_frame

TINY = ["data=synthetic_tiny", "feature=thumbnail"]


@pytest.fixture(scope="module")
def slam_exact() -> SLAMMap:
    return SLAMMap.from_config([*TINY, "index=exact"])


@pytest.mark.parametrize("index", ["dense", "exact"])
def test_query_equals_offline_predict(index: str) -> None:
    slam = SLAMMap.from_config([*TINY, f"index={index}"])
    bench = slam.benchmark
    maps = sorted(r.id for r in bench.by_role("map"))
    for mid in maps:
        assert slam.add(bench.load_image(mid), meta=mid) == len(slam.meta) - 1
    offline = SLAMMap.from_config([*TINY, f"index={index}"]).detector
    from lcdicd_zoo.retrieval.database import FeatureDatabase

    db = slam.detector.index.database
    offline.index.build(FeatureDatabase(db.ids.clone(), db.feats.clone()))
    for q in bench.by_role("query")[:4]:
        image = to_tensor(bench.load_image(q.id))
        got = slam.query(image, k=5)
        ref = offline.n_hypotheses
        offline.n_hypotheses = 5
        pred = offline.predict(Query(q, image, db.ids.clone(), None))
        offline.n_hypotheses = ref
        assert torch.equal(got.hypotheses, pred.hypothesis_ids)
        assert torch.equal(got.scores, pred.hypothesis_scores) and torch.equal(got.loc, pred.loc)
        # the map ids are insertion order: the GT reference is usually found first
        assert set(got.timings) == {"features", "lcd", "icd"}


def test_empty_map_query_and_growth(slam_exact: SLAMMap, tmp_path: Path) -> None:
    slam = SLAMMap(slam_exact.detector, slam_exact.benchmark)
    slam.detector.index.database = None
    bench = slam.benchmark
    first = slam.query_and_add(bench.load_image(bench.images[0].id), meta={"f": 0})
    assert first.loc is None and first.hypotheses.numel() == 0 and slam.num_images == 1
    again = slam.query_and_add(bench.load_image(bench.images[0].id), meta={"f": 1})
    assert again.hypotheses.tolist() == [0] and again.scores[0].item() == 0.0 and slam.num_images == 2
    assert again.loc.shape == (bench.images[0].height, bench.images[0].width) and "add" in again.timings

    saved = slam.save(tmp_path / "map")
    slam.save(tmp_path / "map")  # overwriting is atomic too: no temporary folder is left behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map"]
    back = SLAMMap.load(saved, slam)
    assert back.num_images == 2 and back.meta == {0: {"f": 0}, 1: {"f": 1}}
    assert torch.equal(back.detector.index.database.feats, slam.detector.index.database.feats)
    assert back.add(bench.load_image(bench.images[1].id)) == 2  # ids continue after a load

    manifest = json.loads((saved / "manifest.json").read_text())
    assert manifest["format_version"] == 1 and manifest["proposal"]["_target_"].endswith("Grid5Proposals")
    with pytest.raises(ConfigError, match="built with proposal"):
        SLAMMap.load(saved, [*TINY, "proposal=full"])
    manifest["format_version"] = 99
    (saved / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ConfigError, match="format version 99"):
        SLAMMap.load(saved, slam)


def test_readme_slam_loop_example_runs(tmp_path: Path, monkeypatch, capsys) -> None:
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    code = re.search(r"<!-- slam-loop-example -->\s*```python\n(.*?)```", readme, re.S).group(1)
    assert len(code.strip().splitlines()) <= 15
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert "matches" in capsys.readouterr().out


@pytest.mark.parametrize("index", ["dense", "exact"])
def test_a_ragged_online_map_queries_saves_and_loads(index: str, tmp_path: Path) -> None:
    """proposal=regions with top_k = 40: every frame has its own part count; the grown map equals the
    offline ragged database, a query equals the offline predict, and save / load keeps the mask."""
    from lcdicd_zoo.retrieval.database import FeatureDatabase

    ragged = [*TINY, f"index={index}", "proposal=regions", "proposal.top_k=40"]  # 31 to 46 parts here
    slam = SLAMMap.from_config(ragged)
    bench = slam.benchmark
    maps = sorted(r.id for r in bench.by_role("map"))[:12]
    parts = []
    for mid in maps:
        slam.add(bench.load_image(mid), meta=mid)
        parts.append(slam.detector.encode(to_tensor(bench.load_image(mid)))[1])
    db = slam.detector.index.database
    expected = FeatureDatabase.from_parts(db.ids.clone(), parts)
    assert db.valid is not None and torch.equal(db.valid, expected.valid)
    assert torch.equal(db.feats, expected.feats)
    offline = SLAMMap.from_config(ragged).detector
    offline.index.build(expected)
    q = bench.by_role("query")[0]
    image = to_tensor(bench.load_image(q.id))
    got = slam.query(image, k=4)
    offline.n_hypotheses = 4
    pred = offline.predict(Query(q, image, db.ids.clone(), None))
    assert torch.equal(got.hypotheses, pred.hypothesis_ids) and torch.equal(got.loc, pred.loc)
    back = SLAMMap.load(slam.save(tmp_path / "map"), slam)
    assert torch.equal(back.detector.index.database.valid, expected.valid)
    assert torch.equal(back.query(image, k=4).loc, got.loc)


# ------------------------------------------------------------------ load verifies the save (issue 23)


@pytest.fixture
def saved(slam_exact: SLAMMap, tmp_path: Path) -> tuple[SLAMMap, Path]:
    """A saved map of three frames (grid5 + thumbnail: 6 parts, the full image and 5 regions, of 192 values each)."""
    slam = SLAMMap(slam_exact.detector, slam_exact.benchmark)
    slam.detector.index.database = None
    bench = slam.benchmark
    for rec in bench.images[:3]:
        slam.add(bench.load_image(rec.id), meta=rec.file_name)
    return slam, slam.save(tmp_path / "map")


def _flip_middle(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _rewrite(folder: Path, **changes: object) -> None:
    manifest = json.loads((folder / "manifest.json").read_text())
    for key, value in changes.items():
        if value is None:
            manifest.pop(key, None)
        else:
            manifest[key] = value
    (folder / "manifest.json").write_text(json.dumps(manifest))


DAMAGES = {
    "features missing": (lambda f: (f / "features.pt").unlink(), "features.pt: file missing"),
    "features flipped": (lambda f: _flip_middle(f / "features.pt"), "features.pt: content differs from the manifest (sha256)"),
    "features truncated": (lambda f: (f / "features.pt").write_bytes((f / "features.pt").read_bytes()[:500]), "features.pt: 500 bytes, the manifest records"),
    "manifest truncated": (lambda f: (f / "manifest.json").write_text((f / "manifest.json").read_text()[:40]), "manifest.json: not valid JSON"),
    "manifest a list": (lambda f: (f / "manifest.json").write_text("[]"), "manifest.json: not a JSON object"),
    "manifest missing": (lambda f: (f / "manifest.json").unlink(), "manifest.json: file missing"),
    "count differs": (lambda f: _rewrite(f, num_images=4), "manifest.json: lists 3 images in 'meta' but num_images is 4"),
    "meta key": (lambda f: _rewrite(f, meta={"a": 1, "1": 2, "2": 3}), "field 'meta' has a key that is not an image id"),
    "next_id missing": (lambda f: _rewrite(f, next_id=None), "field 'next_id' is missing or not a int"),
}  # fmt: skip


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_load_refuses_a_damaged_save_naming_the_file(damage: str, saved) -> None:
    slam, folder = saved
    edit, says = DAMAGES[damage]
    edit(folder)
    with pytest.raises(MapError) as err:
        SLAMMap.load(folder, slam)
    message = str(err.value)
    assert says in message and str(folder) in message and "\n" not in message, message


def test_save_records_hashes_and_shapes(saved) -> None:
    """The manifest lists features.pt's size and sha256 and each tensor's shape: 3 frames x 6 grid5
    parts x 192 thumbnail values (8 x 8 x 3)."""
    from lcdicd_zoo.store.digest import sha256_file

    _, folder = saved
    manifest = json.loads((folder / "manifest.json").read_text())
    path = folder / "features.pt"
    assert manifest["files"] == {"features.pt": {"size": path.stat().st_size, "sha256": sha256_file(path)}}
    assert manifest["shapes"] == {"ids": [3], "feats": [3, 6, 192]}


def test_a_consistent_save_of_another_dimension_is_refused(saved) -> None:
    """features.pt replaced by (3, 6, 7) features and the manifest's hashes and shapes rewritten to
    match: the file verifies, but 7 is not the thumbnail's 192."""
    from lcdicd_zoo.store.entry import file_records

    slam, folder = saved
    torch.save({"ids": torch.arange(3), "feats": torch.zeros(3, 6, 7)}, folder / "features.pt")
    _rewrite(folder, files=file_records(folder), shapes={"ids": [3], "feats": [3, 6, 7]})
    with pytest.raises(
        MapError, match=r"features.pt: features of dimension 7, this map's feature extractor gives 192"
    ):
        SLAMMap.load(folder, slam)


def test_an_earlier_save_without_hashes_loads_with_its_shapes_checked(saved) -> None:
    """Saves before issue 23 have no ``files`` / ``shapes``: loaded with a warning; their tensors are
    still checked (a feature file of another dimension, of another count, is refused)."""
    slam, folder = saved
    _rewrite(folder, files=None, shapes=None)
    with pytest.warns(UserWarning, match="saved without file hashes"):
        back = SLAMMap.load(folder, slam)
    assert back.num_images == 3 and back.meta[2] == slam.meta[2]
    torch.save({"ids": torch.arange(3), "feats": torch.zeros(3, 6, 7)}, folder / "features.pt")
    with pytest.warns(UserWarning), pytest.raises(MapError, match="dimension 7"):
        SLAMMap.load(folder, slam)
    torch.save({"ids": torch.arange(2), "feats": torch.zeros(2, 6, 192)}, folder / "features.pt")
    with pytest.warns(UserWarning), pytest.raises(MapError, match=r"ids must be \(3,\) int64"):
        SLAMMap.load(folder, slam)
    (folder / "features.pt").write_bytes((folder / "features.pt").read_bytes()[:300])  # truncated
    with pytest.warns(UserWarning), pytest.raises(MapError, match=r"features.pt: cannot be read \("):
        SLAMMap.load(folder, slam)


def test_load_verifies_before_it_builds_the_detector(tmp_path: Path) -> None:
    """A damaged save is refused before ``from_config`` composes and prepares anything: a bad override
    that composition would reject is never reached."""
    (tmp_path / "map").mkdir()
    (tmp_path / "map" / "manifest.json").write_text("{")
    with pytest.raises(MapError, match="not valid JSON"):
        SLAMMap.load(tmp_path / "map", ["no_such_key=1"])
    with pytest.raises(MapError, match="no such folder"):
        SLAMMap.load(tmp_path / "nowhere", ["no_such_key=1"])


# ------------------------------------------------------------------ frames of every common layout


def _rgb() -> np.ndarray:
    """A 2 x 5 RGB frame: pixel (y, x) = (10 y + x, 100 + x, 200 - y)."""
    y, x = np.mgrid[0:2, 0:5]
    return np.stack([10 * y + x, 100 + x, 200 - y], axis=-1).astype(np.uint8)


def test_frames_of_every_common_layout_give_the_same_image() -> None:
    """HWC uint8 is the reference (to_tensor); CHW uint8, HWC / CHW float in [0, 1], RGBA (alpha
    dropped), uint16 (x 257: 255 * 257 = 65535, the same fraction) and torch tensors of each give it
    exactly; grey (H, W), (H, W, 1), (1, H, W) give three equal channels."""
    rgb = _rgb()
    ref = to_tensor(rgb)
    rgba = np.concatenate([rgb, np.full((2, 5, 1), 7, np.uint8)], axis=-1)
    same = {
        "HWC uint8": rgb,
        "CHW uint8": rgb.transpose(2, 0, 1).copy(),
        "HWC float": rgb.astype(np.float32) / 255,
        "CHW float tensor": ref.clone(),
        "HWC uint8 tensor": torch.from_numpy(rgb),
        "RGBA": rgba,
        "RGBA CHW tensor": torch.from_numpy(rgba).permute(2, 0, 1),
        "uint16": rgb.astype(np.uint16) * 257,
    }
    for name, frame in same.items():
        got = as_frame(frame)
        assert got.shape == (3, 2, 5) and got.dtype == torch.float32, name
        assert torch.allclose(got, ref, atol=1e-7, rtol=0), name
    grey = rgb[..., 0]
    want = torch.from_numpy(grey).float().div(255).expand(3, 2, 5)
    for frame in (grey, grey[..., None], torch.from_numpy(grey)[None], grey.astype(np.float64) / 255):
        assert torch.allclose(as_frame(frame), want, atol=1e-7, rtol=0)


REFUSED_FRAMES = {
    "empty": (np.zeros((0, 0, 3), np.uint8), "frame: empty, shape (0, 0, 3)"),
    "empty width": (np.zeros((5, 0), np.uint8), "frame: empty, shape (5, 0)"),
    "float 0..255": (_rgb().astype(np.float32), "frame: a float frame holds values in [0, 1], got [0, 200]"),
    "NaN": (np.full((2, 2, 3), np.nan, np.float32), "frame: holds NaN or infinite values"),
    "int64": (np.zeros((2, 2, 3), np.int64), "frame: dtype int64 is not an image's"),
    "bool tensor": (torch.zeros(3, 2, 2, dtype=torch.bool), "frame: dtype torch.bool is not an image's"),
    "batch": (torch.zeros(1, 3, 4, 4), "frame: expected (H, W), (H, W, C) or (C, H, W), got shape (1, 3, 4, 4) (a batch?"),
    "1-D": (np.zeros(12, np.uint8), "frame: expected (H, W), (H, W, C) or (C, H, W), got shape (12,)"),
    "ambiguous": (np.zeros((3, 5, 3), np.uint8), "frame: shape (3, 5, 3) is ambiguous"),
    "no channel axis": (np.zeros((5, 6, 7), np.uint8), "frame: shape (5, 6, 7) has no channel axis of 1, 3 or 4"),
    "a list": ([[0, 1], [2, 3]], "frame: expected a numpy array or a torch tensor, got list"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(REFUSED_FRAMES))
def test_frames_that_are_not_images_are_refused_by_name(case: str, slam_exact: SLAMMap) -> None:
    frame, says = REFUSED_FRAMES[case]
    for call in (as_frame, slam_exact.query, slam_exact.add):
        with pytest.raises(FrameError) as err:
            call(frame)
        assert str(err.value).startswith(says) and "\n" not in str(err.value), str(err.value)


@pytest.mark.parametrize("k", [0, -1, 2.5, True, "3"])
def test_k_must_be_a_positive_int(k: object, slam_exact: SLAMMap) -> None:
    """``k=0`` used to mean the default silently (``0 or n_hypotheses``)."""
    with pytest.raises(
        ConfigError, match=r"^k: expected a positive int \(or None: the config's n_hypotheses\)"
    ):
        slam_exact.query(_rgb(), k=k)
