"""The procedural cross-season benchmark generator (tiny preset and single small renders only)."""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml

from lcdicd_zoo.data.format_v1 import CHANGE_KINDS, Benchmark
from lcdicd_zoo.data.synthetic import (
    CATEGORIES,
    PAIRINGS,
    PRESET_OVERRIDES,
    SESSIONS,
    SyntheticConfig,
    generate_benchmark,
    preset_config,
    render_view,
)
from lcdicd_zoo.data.synthetic import config as config_mod

CONF = Path(__file__).resolve().parents[1] / "conf" / "data"


def tiny(**over) -> SyntheticConfig:
    return SyntheticConfig.from_dict(config_mod.deep_merge(preset_config("tiny").to_dict(), over))


def folder_digest(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def tiny_bench(tmp_path_factory) -> Benchmark:
    return generate_benchmark(preset_config("tiny"), tmp_path_factory.mktemp("tiny"), workers=1)


# ------------------------------------------------------------------------------------ determinism


def test_byte_identical_across_runs_and_process_counts(tiny_bench: Benchmark, tmp_path: Path) -> None:
    again = generate_benchmark(preset_config("tiny"), tmp_path / "b", workers=2)
    a, b = folder_digest(tiny_bench.root), folder_digest(again.root)
    assert len(a) == len({im.file_name for im in tiny_bench.images}) + 1  # images + annotations.json
    assert a == b
    assert again == tiny_bench


def test_different_seed_differs(tiny_bench: Benchmark, tmp_path: Path) -> None:
    other = generate_benchmark(tiny(seed=1), tmp_path / "s1", workers=1)
    a, b = folder_digest(tiny_bench.root), folder_digest(other.root)
    assert a.keys() == b.keys()  # the same plan (file names) ...
    differing = [k for k in a if a[k] != b[k]]
    assert len(differing) == len(a)  # ... but every image and the JSON differ
    assert other.info["config_hash"] != tiny_bench.info["config_hash"]


def test_written_images_equal_render_view(tiny_bench: Benchmark) -> None:
    cfg = preset_config("tiny")
    for im in tiny_bench.images[:: max(len(tiny_bench.images) // 8, 1)]:
        view = render_view(cfg, im.place, im.session)
        assert np.array_equal(tiny_bench.load_image(im), view.image), im.file_name


# ------------------------------------------------------------------------------------ annotations


def _box(mask: np.ndarray) -> tuple[float, float, float, float] | None:
    ys, xs = np.nonzero(mask)
    if ys.size == 0:
        return None
    return float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)


def _expected_changes(cfg: SyntheticConfig, place: int, q: str, r: str) -> tuple[list[tuple], int]:
    """Independent recomputation from rendered masks: [(category, change, x0, y0, x1, y1)], dropped."""
    vq = render_view(cfg, place, q)
    vr = render_view(cfg, place, r, camera_session=q)  # the reference's objects seen by the query camera
    h, w = vq.image.shape[:2]
    min_area = cfg.objects.min_visible_area_frac * w * h
    out, dropped = [], 0
    for slot in set(vq.objects) | set(vr.objects):
        a, b = vq.objects.get(slot), vr.objects.get(slot)
        if a is not None and b is not None and a.uid == b.uid:
            continue
        if a is not None and b is not None:
            kind, cat, mask = "replaced", a.category, vq.object_masks[slot] | vr.object_masks[slot]
        elif a is not None:
            kind, cat, mask = "appeared", a.category, vq.object_masks[slot]
        else:
            kind, cat, mask = "disappeared", b.category, vr.object_masks[slot]
        box = _box(mask)
        side = cfg.objects.min_visible_side_px
        if box is None or mask.sum() < min_area or box[2] - box[0] < side or box[3] - box[1] < side:
            dropped += 1
            continue
        out.append((cat, kind, *box))
    return sorted(out), dropped


def _annotated(bench: Benchmark, qid: int) -> list[tuple]:
    out = []
    for a in bench.annotations_of(qid):
        x0, y0, x1, y1 = a.xyxy
        out.append((bench.category_name(a.category_id), a.change, x0, y0, x1, y1))
    return sorted(out)


def test_annotations_match_rendered_masks(tiny_bench: Benchmark) -> None:
    cfg = preset_config("tiny")
    total_dropped = 0
    for q in tiny_bench.by_role("query"):
        r = tiny_bench.image(tiny_bench.reference_of(q.id))
        expected, dropped = _expected_changes(cfg, q.place, q.session, r.session)
        total_dropped += dropped
        got = _annotated(tiny_bench, q.id)
        assert len(got) == len(expected), (q.file_name, got, expected)
        for g, e in zip(got, expected, strict=True):
            assert g[:2] == e[:2], (q.file_name, g, e)
            # The annotated box contains the rendered object's box ...
            assert g[2] <= e[2] and g[3] <= e[3] and g[4] >= e[4] and g[5] >= e[5], (q.file_name, g, e)
            # ... and is tight to it (all kinds are mask boxes here, so within 1 px everywhere).
            assert max(abs(gv - ev) for gv, ev in zip(g[2:], e[2:], strict=True)) <= 1.0, (q.file_name, g, e)
    assert tiny_bench.info["dropped_small_changes"] == total_dropped
    assert len(tiny_bench.annotations) > 0


def test_annotation_fields(tiny_bench: Benchmark) -> None:
    names = {c.name for c in tiny_bench.categories}
    assert names == set(CATEGORIES)
    for a in tiny_bench.annotations:
        im = tiny_bench.image(a.image_id)
        # changes on queries; since format 1.2 object boxes (change None) on train images
        assert (im.role, a.change in CHANGE_KINDS) in (("query", True), ("train", False))
        assert a.change in CHANGE_KINDS or a.change is None
        x, y, w, h = a.bbox
        assert x >= 0 and y >= 0 and x + w <= im.width and y + h <= im.height
        assert a.area == pytest.approx(w * h)


def test_masks_cover_the_drawn_objects() -> None:
    """Pixels inside an object's mask really change when the objects are removed from the scene."""
    cfg = preset_config("tiny")
    empty = tiny(objects={"fill_prob": 0.0})
    checked = 0
    for place in range(6):
        for s in SESSIONS:
            v = render_view(cfg, place, s)
            bare = render_view(empty, place, s)
            diff = np.abs(v.image.astype(int) - bare.image.astype(int)).max(-1)
            for slot, m in v.object_masks.items():
                if m.sum() >= 20:
                    assert diff[m].mean() > 12, (place, s, slot, diff[m].mean())
                    checked += 1
            if not v.object_masks:
                assert diff.max() <= 0  # no object, no difference (streams are independent)
    assert checked > 5


def test_min_visible_size_rule(tiny_bench: Benchmark, tmp_path: Path) -> None:
    cfg = preset_config("tiny")
    side = cfg.objects.min_visible_side_px
    for a in tiny_bench.annotations:
        assert a.bbox[2] >= side and a.bbox[3] >= side
    strict = generate_benchmark(tiny(objects={"min_visible_area_frac": 0.02}), tmp_path / "strict", workers=1)
    lax = generate_benchmark(
        tiny(objects={"min_visible_area_frac": 0.0, "min_visible_side_px": 1}), tmp_path / "lax", workers=1
    )
    # the changes (the train images' object boxes follow the same size rule, and are not counted here)
    n, ns, nl = (len(b.change_annotations) for b in (tiny_bench, strict, lax))
    assert ns < n <= nl
    # Every change is either annotated or counted as dropped: the totals agree across rules.
    assert ns + strict.info["dropped_small_changes"] == n + tiny_bench.info["dropped_small_changes"]
    assert nl + lax.info["dropped_small_changes"] == n + tiny_bench.info["dropped_small_changes"]
    # What the strict rule keeps has at least 2 % of the image in changed pixels.
    scfg = tiny(objects={"min_visible_area_frac": 0.02})
    for q in strict.by_role("query"):
        r = strict.image(strict.reference_of(q.id))
        # Sorted (category, change, x0, y0, x1, y1) tuples with whole-pixel box edges: compared exactly.
        # (Newer pytest.approx rejects tuples nested in a list; older ones compared them with == anyway.)
        assert _annotated(strict, q.id) == _expected_changes(scfg, q.place, q.session, r.session)[0]


# ------------------------------------------------------------------------------------ roles, pairs


def test_every_query_has_one_pair_to_same_place_other_session(tiny_bench: Benchmark) -> None:
    queries = tiny_bench.by_role("query")
    assert len(queries) == 12
    per_query = Counter(p.query_id for p in tiny_bench.pairs)
    assert set(per_query) == {q.id for q in queries} and set(per_query.values()) == {1}
    for q in queries:
        r = tiny_bench.image(tiny_bench.reference_of(q.id))
        assert r.role == "map" and r.place == q.place and r.session != q.session
        assert (tiny_bench.root / r.file_name).is_file() and (tiny_bench.root / q.file_name).is_file()


def test_roles_and_places(tiny_bench: Benchmark) -> None:
    cfg = preset_config("tiny")
    train = {im.place for im in tiny_bench.by_role("train")}
    maps = {im.place for im in tiny_bench.by_role("map")}
    query = {im.place for im in tiny_bench.by_role("query")}
    assert len(train) == cfg.n_train_places and len(query) == cfg.n_route_places
    assert not train & (maps | query)
    distractors = maps - query
    assert len(distractors) == cfg.n_distractor_places
    assert all(im.place not in distractors for im in tiny_bench.by_role("query"))
    assert all(im.place is not None for im in tiny_bench.images)
    # One file per (place, session); a file is shared only by a query and a map record of that view.
    by_file: dict[str, set] = {}
    for im in tiny_bench.images:
        by_file.setdefault(im.file_name, set()).add((im.place, im.session))
        assert im.file_name.endswith(f"_{im.session}.png")
    assert all(len(v) == 1 for v in by_file.values())
    assert len(tiny_bench.by_role("train")) == cfg.n_train_places * cfg.train_sessions_per_place


def test_all_twelve_pairings_balanced(tiny_bench: Benchmark, tmp_path: Path) -> None:
    def pairings(b: Benchmark) -> Counter:
        return Counter((b.image(p.query_id).session, b.image(p.reference_id).session) for p in b.pairs)

    assert set(pairings(tiny_bench)) == set(PAIRINGS) and len(PAIRINGS) == 12
    cfg = tiny(image_width=48, image_height=36, n_route_places=9, queries_per_place=3, n_distractor_places=1,
               n_train_places=0)  # fmt: skip
    b = generate_benchmark(cfg, tmp_path / "pairs", workers=1)
    c = pairings(b)
    assert set(c) == set(PAIRINGS)
    assert max(c.values()) - min(c.values()) <= 1
    assert all(q != r for q, r in c)


# ------------------------------------------------------------------------------------ config


def test_from_dict_rejects_unknown_keys() -> None:
    with pytest.raises(ValueError, match="unknown key 'n_places'"):
        SyntheticConfig.from_dict({"n_places": 3})
    with pytest.raises(ValueError, match=r"generator\.camera: unknown key 'max_roll'"):
        SyntheticConfig.from_dict({"camera": {"max_roll": 1.0}})
    with pytest.raises(ValueError, match=r"generator\.seasons: unknown key 'XX'"):
        SyntheticConfig.from_dict({"seasons": {"XX": {}}})
    with pytest.raises(ValueError, match="image_width"):
        SyntheticConfig.from_dict({"image_width": "320"})
    with pytest.raises(ValueError, match="fill_prob"):
        SyntheticConfig.from_dict({"objects": {"fill_prob": 1.5}})


def test_from_dict_roundtrip_and_partial_nested() -> None:
    cfg = SyntheticConfig()
    assert SyntheticConfig.from_dict(cfg.to_dict()) == cfg
    part = SyntheticConfig.from_dict({"seasons": {"WI": {"snowfall": 0.1}}})
    assert part.seasons.WI.snowfall == 0.1
    # The other winter keys keep the winter defaults, not SeasonStyle's generic defaults.
    assert dataclasses.replace(part.seasons.WI, snowfall=cfg.seasons.WI.snowfall) == cfg.seasons.WI
    assert isinstance(part.seasons.WI.foliage_rgb, tuple)
    from omegaconf import OmegaConf  # what the Hydra loader passes (lists become ListConfig)

    assert SyntheticConfig.from_dict(OmegaConf.create(cfg.to_dict())) == cfg


def test_config_hash(monkeypatch: pytest.MonkeyPatch) -> None:
    a, b = SyntheticConfig(), SyntheticConfig()
    h = a.config_hash()
    assert h == b.config_hash() and len(h) == 16 and int(h, 16) >= 0
    assert SyntheticConfig.from_dict({"camera": {"max_rotation_deg": 2.0}}).config_hash() != h
    monkeypatch.setattr(config_mod, "GENERATOR_VERSION", config_mod.GENERATOR_VERSION + "-next")
    assert a.config_hash() != h


def test_info(tiny_bench: Benchmark) -> None:
    info = tiny_bench.info
    cfg = preset_config("tiny")
    assert info["name"] == "synthetic-tiny"
    assert info["config_hash"] == cfg.config_hash()
    assert info["config"] == cfg.to_dict()
    assert info["generator_version"] == config_mod.GENERATOR_VERSION
    assert info["description"]
    assert tiny(n_train_places=2).config_hash() != cfg.config_hash()


def _load_yaml(name: str) -> dict:
    return yaml.safe_load((CONF / name).read_text())


def test_default_yaml_equals_dataclass_defaults() -> None:
    d = _load_yaml("synthetic.yaml")
    assert list(d) == ["kind", "preset", "cache_dir", "export_dir", "workers", "generator"]
    assert d["kind"] == "synthetic" and d["preset"] == "default"
    assert d["cache_dir"] is None and d["export_dir"] is None
    assert d["generator"] == SyntheticConfig().to_dict()
    assert preset_config("default") == SyntheticConfig()
    # Every key line carries a comment.
    lines = (CONF / "synthetic.yaml").read_text().splitlines()
    body = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    assert [ln for ln in body if " # " not in ln] == []


@pytest.mark.parametrize("name", ["tiny", "paper"])
def test_preset_yaml_overrides(name: str) -> None:
    d = _load_yaml(f"synthetic_{name}.yaml")
    assert d["defaults"] == ["synthetic", "_self_"]
    assert d["preset"] == name
    assert d["generator"] == PRESET_OVERRIDES[name]
    merged = config_mod.deep_merge(_load_yaml("synthetic.yaml")["generator"], d["generator"])
    assert SyntheticConfig.from_dict(merged) == preset_config(name)


def test_hydra_composes_preset(tmp_path: Path) -> None:
    from hydra import compose, initialize_config_dir

    (tmp_path / "data").mkdir()
    for f in CONF.glob("synthetic*.yaml"):
        (tmp_path / "data" / f.name).write_text(f.read_text())
    (tmp_path / "main.yaml").write_text("defaults:\n  - data: synthetic\n  - _self_\n")
    with initialize_config_dir(config_dir=str(tmp_path), version_base="1.3"):
        cfg = compose(config_name="main", overrides=["data=synthetic_tiny"])
    from omegaconf import OmegaConf

    data = OmegaConf.to_container(cfg.data, resolve=True)
    assert data["preset"] == "tiny" and data["kind"] == "synthetic"
    assert SyntheticConfig.from_dict(data["generator"]) == preset_config("tiny")


def test_render_view_shapes() -> None:
    cfg = preset_config("tiny")
    v = render_view(cfg, 0, "WI")
    assert v.image.shape == (cfg.image_height, cfg.image_width, 3) and v.image.dtype == np.uint8
    for m in v.object_masks.values():
        assert m.shape == v.image.shape[:2] and m.dtype == bool
    w = render_view(cfg, 0, "SU", camera_session="WI")
    assert np.allclose(w.homography, v.homography)
    assert not np.allclose(render_view(cfg, 0, "SU").homography, v.homography)


# ------------------------------------------------------------------------------ train pairs (1.3)

#: sha256 over the tiny preset's image files (path + content) and its images / categories /
#: annotations / pairs sections, as main's generator wrote them at de1932d, before train pairs
#: existed (under the versions below: rendering is bit-exact only for the same numpy / OpenCV)
TINY_BEFORE_TRAIN_PAIRS = "3dd4c24c30d5268a3fd5750ca67029637a9def205729856681bd46df3cfb3111"
TINY_BEFORE_VERSIONS = {"numpy": "2.4.6", "opencv-python-headless": "5.1.0.95"}


def content_digest_before_train_pairs(root: Path) -> str:
    """The digest of :data:`TINY_BEFORE_TRAIN_PAIRS`: every image and every record but the info."""
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.png")):
        h.update(str(p.relative_to(root)).encode())
        h.update(hashlib.sha256(p.read_bytes()).digest())
    d = json.loads((root / "annotations.json").read_text())
    sections = {k: d[k] for k in ("images", "categories", "annotations", "pairs")}
    h.update(json.dumps(sections, sort_keys=True).encode())
    return h.hexdigest()


def test_train_pairs_change_no_image_and_no_record_of_before(tiny_bench: Benchmark, tmp_path: Path) -> None:
    """Train pairs are added without moving a byte of the images, the annotation records or the pairs:
    the same with and without them here, and the same as main's generator before them."""
    none = generate_benchmark(tiny(train_pairs_per_place=0), tmp_path / "none", workers=1)
    assert none.train_pairs == [] and none.info["version"] == "1.2"  # the lowest version that holds it
    assert "train_pairs" not in json.loads((none.root / "annotations.json").read_text())
    assert tiny_bench.train_pairs and tiny_bench.info["version"] == "1.3"
    assert content_digest_before_train_pairs(none.root) == content_digest_before_train_pairs(tiny_bench.root)
    assert none.info["dropped_small_changes"] == tiny_bench.info["dropped_small_changes"]
    here = {name: importlib.metadata.version(name) for name in TINY_BEFORE_VERSIONS}
    if here != TINY_BEFORE_VERSIONS:
        pytest.skip(f"the digest of before was taken under {TINY_BEFORE_VERSIONS}; here {here}")
    assert content_digest_before_train_pairs(tiny_bench.root) == TINY_BEFORE_TRAIN_PAIRS


def test_train_pairs_are_every_ordered_pairing_of_each_train_place(tiny_bench: Benchmark) -> None:
    """The tiny preset: 3 train places x 4 sessions -> 4 * 3 = 12 ordered pairings each, 36 pairs,
    each between two train images of one place, ids 1..36, change ids 1..n in order."""
    cfg = preset_config("tiny")
    by_place: dict[int, set[tuple[str, str]]] = {}
    for tp in tiny_bench.train_pairs:
        q, r = tiny_bench.image(tp.query_id), tiny_bench.image(tp.reference_id)
        assert q.role == r.role == "train" and q.place == r.place and q.session != r.session
        key = (q.session, r.session)
        assert key not in by_place.setdefault(q.place, set())
        by_place[q.place].add(key)
    assert len(by_place) == cfg.n_train_places
    every = {(a, b) for a in SESSIONS for b in SESSIONS if a != b}
    assert all(pairings == every for pairings in by_place.values())
    assert [tp.id for tp in tiny_bench.train_pairs] == list(range(1, 37))
    ids = [a.id for tp in tiny_bench.train_pairs for a in tp.changes]
    assert ids == list(range(1, len(ids) + 1))
    assert tiny_bench.info["n_train_pairs"] == 36


def test_train_pair_changes_follow_the_query_rule(tiny_bench: Benchmark) -> None:
    """Each train pair's changes are those :func:`compute_changes` gives for the two sessions' label maps
    seen by the train query's camera (the rule of a query's annotations), boxes inside the query."""
    from lcdicd_zoo.data.synthetic.generator import plan_places, render_place

    cfg = preset_config("tiny")
    plans = [p for p in plan_places(cfg) if p.kind == "train"]
    res = render_place(cfg, plans[0], None)
    ids = {(im.place, im.session): im.id for im in tiny_bench.by_role("train")}
    by_key = {(tp.query_id, tp.reference_id): tp for tp in tiny_bench.train_pairs}
    kinds = Counter()
    for (q, r), changes in res.train_changes.items():
        tp = by_key[(ids[(plans[0].place, q)], ids[(plans[0].place, r)])]
        assert [(a.bbox, a.change, a.area, a.segmentation) for a in tp.changes] == [
            (c.bbox, c.change, c.bbox[2] * c.bbox[3], None) for c in changes
        ]
        kinds.update(c.change for c in changes)
    assert set(kinds) <= {"appeared", "disappeared", "replaced"}
    assert sum(kinds.values()) > 0


def test_train_pairs_per_place_knob(tmp_path: Path) -> None:
    """k = 5 of a place's 12 pairings: 5 distinct ones per place, the first five of PAIRINGS from offset
    place index * 5 (mod 12): place 0 -> PAIRINGS[0..4], place 1 -> PAIRINGS[5..9]."""
    from lcdicd_zoo.data.synthetic.generator import plan_places

    plans = [p for p in plan_places(tiny(train_pairs_per_place=5)) if p.kind == "train"]
    assert plans[0].train_pairs == PAIRINGS[0:5] and plans[1].train_pairs == PAIRINGS[5:10]
    assert plans[2].train_pairs == (*PAIRINGS[10:12], *PAIRINGS[0:3])
    two = [p for p in plan_places(tiny(train_sessions_per_place=2)) if p.kind == "train"]
    assert [len(p.train_pairs) for p in two] == [2, 2, 2]  # capped at n * (n - 1) = 2
    with pytest.raises(ValueError, match="generator.train_pairs_per_place: must be 0..12, got 13"):
        tiny(train_pairs_per_place=13)
