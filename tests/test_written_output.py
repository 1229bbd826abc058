"""The written-output contract (docs/architecture.md §9.1), nothing loaded can run code (§4), and
predict's output names (§7): what a command may replace, what it refuses, what it leaves behind."""

from __future__ import annotations

import itertools
import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from helpers import compose, run_cli
from hydra.utils import instantiate

from lcdicd_zoo.commands.predict import output_names
from lcdicd_zoo.commands.predict import run as run_predict
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.store import read_manifest, write_manifest
from lcdicd_zoo.store.outputs import MARKER, publish, temp_folder, why_not_replaceable

# ------------------------------------------------------------------------------------------ helpers


def error_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("error:")]


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` with its bytes: what must survive a refused command unchanged."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def leftovers(folder: Path) -> list[str]:
    """Temporary or set-aside folders and files a command may have left anywhere under ``folder``."""
    return sorted(str(p) for p in folder.rglob("*") if ".tmp-" in p.name or ".old-" in p.name)


def make_pairs(src: Path) -> None:
    """A ``pairs`` layout (t0/, t1/, mask/): one pair ``a`` with a 4 x 6 changed blob."""
    rng = np.random.default_rng(0)
    for sub in ("t0", "t1"):
        (src / sub).mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(src / sub / "a.png"), rng.integers(0, 256, (30, 40, 3), dtype=np.uint8))
    mask = np.zeros((30, 40), np.uint8)
    mask[2:6, 3:9] = 255
    (src / "mask").mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(src / "mask" / "a.png"), mask)


RUNS = itertools.count()


def convert_cli(src: Path, dst: Path, tmp_path: Path, monkeypatch, *extra: str) -> tuple[int, str]:
    """``convert pairs SRC DST *extra`` with a run folder of its own under ``tmp_path/runs``."""
    run_dir = tmp_path / "runs" / f"r{next(RUNS)}"
    return run_cli(
        ["convert", "pairs", str(src), str(dst), f"hydra.run.dir={run_dir}", *extra], tmp_path, monkeypatch
    )


# ------------------------------------------------------------------------ 1. convert: DST vs SRC


@pytest.mark.parametrize(
    ("where", "message"),
    [
        ("parent", "holds the source folder"),
        ("same", "is the source folder"),
        ("inside", "lies inside the source folder"),
    ],
)
def test_convert_refuses_dst_around_equal_to_or_inside_src(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str, message: str
) -> None:
    """With convert.overwrite=true too: DST = SRC's parent (the reported data loss: it deleted the
    source), DST = SRC, DST = SRC/out. Exit 2, one line, SRC byte-identical, nothing else written."""
    src = tmp_path / "data" / "src"
    make_pairs(src)
    before = snapshot(tmp_path / "data")
    dst = {"parent": src.parent, "same": src, "inside": src / "out"}[where]
    code, out = convert_cli(src, dst, tmp_path, monkeypatch, "convert.overwrite=true")
    assert code == 2, out
    lines = error_lines(out)
    assert len(lines) == 1 and message in lines[0] and "convert DST" in lines[0], out
    assert snapshot(tmp_path / "data") == before
    assert not leftovers(tmp_path) and not (tmp_path / "runs").exists()


def test_convert_dst_through_a_link_to_src_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A DST that names SRC's parent through a symbolic link is the same folder: refused as such."""
    src = tmp_path / "data" / "src"
    make_pairs(src)
    (tmp_path / "alias").symlink_to(tmp_path / "data")
    code, out = convert_cli(src, tmp_path / "alias", tmp_path, monkeypatch, "convert.overwrite=true")
    assert code == 2 and "holds the source folder" in out and (src / "mask" / "a.png").is_file()


# --------------------------------------------------------------- 1. convert: what it may replace


def test_convert_replaces_only_its_own_previous_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """First run: an empty DST folder is used; the output carries the marker listing every file.
    Second run: refused without overwrite, replaced with it (no .old-/.tmp- left). A file the user
    added makes it not convert's own any more: refused, the file kept."""
    src, dst = tmp_path / "src", tmp_path / "out"
    make_pairs(src)
    dst.mkdir()
    code, out = convert_cli(src, dst, tmp_path, monkeypatch)
    assert code == 0, out
    marker = json.loads((dst / MARKER).read_text())
    files = sorted(p.relative_to(dst).as_posix() for p in dst.rglob("*") if p.is_file() and p.name != MARKER)
    assert marker == {"written_by": "convert", "files": files} and "annotations.json" in files

    code, out = convert_cli(src, dst, tmp_path, monkeypatch)
    assert code == 2 and "holds a previous conversion (convert.overwrite=true replaces it)" in out

    first = snapshot(dst)
    (dst / "annotations.json").write_text("{}")  # so the replacement is seen
    code, out = convert_cli(src, dst, tmp_path, monkeypatch, "convert.overwrite=true")
    assert code == 0, out
    assert snapshot(dst) == first and not leftovers(tmp_path)
    assert load_benchmark(dst).info["source"]["format"] == "pairs"

    (dst / "my_notes.txt").write_text("mine")
    code, out = convert_cli(src, dst, tmp_path, monkeypatch, "convert.overwrite=true")
    assert code == 2 and "holds my_notes.txt, which convert did not write" in error_lines(out)[0]
    assert (dst / "my_notes.txt").read_text() == "mine" and (dst / "annotations.json").is_file()


@pytest.mark.parametrize("kind", ["user folder", "benchmark without marker", "file", "link"])
def test_convert_refuses_to_replace_what_it_did_not_write(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, small_benchmark: Path, kind: str
) -> None:
    """convert.overwrite=true over a folder of the user's (even a valid format-v1 benchmark: only the
    marker says convert wrote it), a plain file or a link: exit 2, one line, nothing changed."""
    src, dst = tmp_path / "src", tmp_path / "out"
    make_pairs(src)
    if kind == "user folder":
        dst.mkdir()
        (dst / "thesis.tex").write_text("years of work")
    elif kind == "benchmark without marker":
        shutil.copytree(small_benchmark, dst)
    elif kind == "file":
        dst.write_text("a file")
    else:
        (tmp_path / "real").mkdir()
        dst.symlink_to(tmp_path / "real")
    before = (
        snapshot(tmp_path / "real")
        if kind == "link"
        else (snapshot(dst) if dst.is_dir() else dst.read_bytes())
    )
    code, out = convert_cli(src, dst, tmp_path, monkeypatch, "convert.overwrite=true")
    assert code == 2 and len(error_lines(out)) == 1, out
    not_own = "is not a folder convert wrote"
    expected = {"user folder": not_own, "benchmark without marker": not_own,
                "file": "is a file, not a folder", "link": "is a symbolic link"}[kind]  # fmt: skip
    assert expected in error_lines(out)[0]
    after = (
        snapshot(tmp_path / "real")
        if kind == "link"
        else (snapshot(dst) if dst.is_dir() else dst.read_bytes())
    )
    assert after == before and not leftovers(tmp_path)


def test_a_failed_conversion_keeps_the_previous_output_and_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A layout refused half-way (a mask without its partner image) over a previous output with
    overwrite=true: the previous output is untouched, no temporary folder remains."""
    src, dst = tmp_path / "src", tmp_path / "out"
    make_pairs(src)
    assert convert_cli(src, dst, tmp_path, monkeypatch)[0] == 0
    before = snapshot(dst)
    (src / "t1" / "a.png").unlink()
    code, out = convert_cli(src, dst, tmp_path, monkeypatch, "convert.overwrite=true")
    assert code == 2 and len(error_lines(out)) == 1, out
    assert snapshot(dst) == before and not leftovers(tmp_path)


# -------------------------------------------------------------------------------- 1. publish


def test_publish_puts_the_previous_output_back_when_the_rename_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The last rename (temporary -> DST) fails: DST is the previous output again, and neither the
    temporary folder nor the set-aside copy is left."""
    dst = tmp_path / "out"
    dst.mkdir()
    (dst / "f.txt").write_text("old")
    (dst / MARKER).write_text(json.dumps({"written_by": "k", "files": ["f.txt"]}))
    assert why_not_replaceable(dst, "k") is None
    assert "is not a folder other wrote" in why_not_replaceable(dst, "other")
    tmp = temp_folder(dst)
    (tmp / "f.txt").write_text("new")
    real = Path.rename

    def failing(self: Path, target):  # noqa: ANN001
        if ".tmp-" in self.name:
            raise OSError("disk full")
        return real(self, target)

    monkeypatch.setattr(Path, "rename", failing)
    with pytest.raises(OSError, match="disk full"):
        publish(tmp, dst, "k")
    monkeypatch.setattr(Path, "rename", real)
    assert (dst / "f.txt").read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    tmp = temp_folder(dst)
    (tmp / "f.txt").write_text("new")
    publish(tmp, dst, "k")
    assert (dst / "f.txt").read_text() == "new" and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


# ------------------------------------------------------------------------------ 1. data.export_dir


def test_export_dir_refuses_a_folder_it_did_not_write(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, small_benchmark: Path
) -> None:
    """``benchmark data.export_dir=<an existing benchmark>``: exit 2 before the benchmark is even
    loaded (the run folder is gone again), the other benchmark byte-identical."""
    other = tmp_path / "other"
    shutil.copytree(small_benchmark, other)
    before = snapshot(other)
    run_dir = tmp_path / "run"
    code, out = run_cli(
        ["benchmark", "data=folder", f"data.root={small_benchmark}", f"data.export_dir={other}",
         f"hydra.run.dir={run_dir}"], tmp_path, monkeypatch,
    )  # fmt: skip
    assert code == 2 and len(error_lines(out)) == 1, out
    assert f"data.export_dir: {other} is not empty and is not a folder data.export_dir wrote" in out
    assert snapshot(other) == before and not run_dir.exists() and not leftovers(tmp_path)


def test_export_dir_replaces_its_own_export_only(tmp_path: Path, small_benchmark: Path) -> None:
    """An export, exported again over itself (replaced by rename, no flag needed: it is the same
    command's output), then refused once the user put a file of theirs in it; inside the benchmark's
    own folder it is refused before anything is written."""
    export = tmp_path / "export"
    cfg = {"kind": "folder", "root": str(small_benchmark), "check_images": True, "export_dir": str(export)}
    load_from_config(cfg)
    assert load_benchmark(export) == load_benchmark(small_benchmark)
    assert json.loads((export / MARKER).read_text())["written_by"] == "data.export_dir"
    (export / "annotations.json").write_text("{}")
    load_from_config(cfg)
    assert load_benchmark(export) == load_benchmark(small_benchmark) and not leftovers(tmp_path)
    (export / "img" / "extra.png").write_bytes(b"mine")
    with pytest.raises(UserError, match=r"holds img/extra.png, which data.export_dir did not write"):
        load_from_config(cfg)
    assert (export / "img" / "extra.png").read_bytes() == b"mine"
    before = snapshot(small_benchmark)
    inside = {**cfg, "export_dir": str(small_benchmark / "copy")}
    with pytest.raises(UserError, match="lies inside the source folder"):
        load_from_config(inside)
    assert snapshot(small_benchmark) == before


# ---------------------------------------------------------------------------------- 1. export out=


def test_export_out_refuses_a_folder_it_did_not_write(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, small_benchmark: Path
) -> None:
    """``export out=<a folder of the user's with a manifest.json of its own>``: exit 2 before any work
    (no model trained, the run folder gone), the folder unchanged."""
    pytest.importorskip("onnxruntime")
    out = tmp_path / "mine"
    out.mkdir()
    (out / "manifest.json").write_text('{"kind": "my own"}')
    (out / "model.onnx").write_bytes(b"my model")
    before, run_dir = snapshot(out), tmp_path / "run"
    code, text = run_cli(
        ["export", f"out={out}", "data=folder", f"data.root={small_benchmark}", f"hydra.run.dir={run_dir}"],
        tmp_path, monkeypatch,
    )  # fmt: skip
    assert code == 2 and len(error_lines(text)) == 1, text
    assert f"error: out: {out} is not empty and is not a folder export wrote; name another folder" in text
    assert snapshot(out) == before and not run_dir.exists() and not leftovers(tmp_path)


def test_export_replaces_a_previous_export_holding_only_its_files(tmp_path: Path) -> None:
    """A previous export is its manifest (kind onnx_export) and the files its graphs list; a file
    added beside them makes it the user's."""
    from lcdicd_zoo.commands.export import export_files

    out = tmp_path / "onnx"
    out.mkdir()
    (out / "manifest.json").write_text(json.dumps({"kind": "onnx_export", "graphs": [{"file": "a.onnx"}]}))
    (out / "a.onnx").write_bytes(b"graph")
    assert export_files(out) == {"manifest.json", "a.onnx"}
    assert why_not_replaceable(out, "export", export_files) is None
    (out / "notes.txt").write_text("mine")
    assert "holds notes.txt, which export did not write" in why_not_replaceable(out, "export", export_files)


# ------------------------------------------------------------------------------- 1. SLAMMap.save


@pytest.fixture(scope="module")
def slam():
    from lcdicd_zoo.online import SLAMMap

    s = SLAMMap.from_config(["data=synthetic_tiny", "feature=thumbnail", "index=exact"])
    s = SLAMMap(s.detector, s.benchmark)
    s.detector.index.database = None
    s.add(s.benchmark.load_image(s.benchmark.images[0].id), meta={"f": 0})
    return s


def test_slam_save_refuses_a_folder_or_file_that_is_not_a_saved_map(slam, tmp_path: Path) -> None:
    """A folder of the user's and a plain file are refused by name and left as they were (the reported
    loss: save deleted the folder; over a file it left ``.<name>.old-<pid>`` behind); a saved map with
    a file of the user's added is refused too."""
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "a.jpg").write_bytes(b"holiday")
    with pytest.raises(
        UserError, match=r"SLAMMap.save: .*photos is not empty and is not a folder SLAMMap.save wrote"
    ):
        slam.save(folder)
    assert (folder / "a.jpg").read_bytes() == b"holiday"
    file = tmp_path / "notes"
    file.write_text("x")
    with pytest.raises(UserError, match="is a file, not a folder"):
        slam.save(file)
    assert file.read_text() == "x"
    saved = slam.save(tmp_path / "map")
    (saved / "mine.txt").write_text("y")
    with pytest.raises(UserError, match="holds mine.txt, which SLAMMap.save did not write"):
        slam.save(saved)
    assert (saved / "mine.txt").read_text() == "y"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map", "notes", "photos"]


def test_slam_save_replaces_a_saved_map_and_leaves_nothing_on_failure(
    slam, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Saved twice (replaced), then a save that fails while writing: the previous save is intact and
    no ``.tmp-`` / ``.old-`` sibling remains either time."""
    import lcdicd_zoo.online as online

    saved = slam.save(tmp_path / "map")
    slam.save(tmp_path / "map")
    before = snapshot(saved)
    assert sorted(before) == ["features.pt", "manifest.json"]

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(online.torch, "save", broken)
    with pytest.raises(OSError, match="disk full"):
        slam.save(saved)
    assert snapshot(saved) == before and sorted(p.name for p in tmp_path.iterdir()) == ["map"]


# ------------------------------------------------------------- 2. nothing loaded can run code


class _Plant:
    """Pickles as "call open(marker, 'w')": loading it with weights_only=False creates the marker."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def plant(path: Path, marker: Path, layout: str = "state_dict") -> Path:
    """Write a torch file at ``path`` shaped as the loader expects, with the code-running object inside."""
    path.parent.mkdir(parents=True, exist_ok=True)
    bomb = _Plant(marker)
    payload = {
        "state_dict": {"state_dict": bomb},
        "network": {"network": bomb, "state_dict": {}},
        "resume": {"epoch": 0, "global_step": 0, "state_dict": bomb},
        "features": {"ids": torch.arange(3), "feats": bomb},
        "vocabulary": {"centres": bomb, "idf": torch.ones(2)},
    }[layout]
    torch.save(payload, path)
    return path


def assert_refused(exc: pytest.ExceptionInfo, path: Path, marker: Path) -> None:
    message = str(exc.value)
    assert str(path) in message and "\n" not in message, message
    assert not marker.exists(), "the planted pickle ran"


def test_the_planted_pickle_does_run_code_when_loaded_unsafely(tmp_path: Path) -> None:
    """The control: without weights_only the file above runs its code (so the tests below can fail)."""
    marker = tmp_path / "ran"
    path = plant(tmp_path / "x.pt", marker, "resume")
    torch.load(path, weights_only=False)["state_dict"].close()
    assert marker.exists()


GENERIC = ["generic_ae.module.net.channels=[16,8,8]", "generic_ae.module.net.input_size=[32,32]",
           "generic_ae.batch_size=4", "generic_ae.max_epochs=2"]  # fmt: skip
BASELINE = ["model=ae_baseline", "ae_baseline.k=2", "ae_baseline.batch_size=4",
            "ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=1", "ae_baseline.init=scratch",
            "ae_baseline.kmeans.n_init=1", "ae_baseline.module.net.channels=[16,8,8]",
            "ae_baseline.module.net.input_size=[32,32]"]  # fmt: skip


def _ctx(tmp_path: Path, trainer: dict) -> RunContext:
    return RunContext(seed=0, trainer=trainer, cache_dir=str(tmp_path / "cache"), work_dir=tmp_path / "w")


@pytest.mark.parametrize(
    ("overrides", "where"),
    [
        (GENERIC, "resume.ckpt"),
        (BASELINE, "clusters/all_00/resume.ckpt"),
    ],
    ids=["generic_ae", "ae_baseline_cluster"],
)  # fmt: skip
def test_a_planted_resume_checkpoint_is_refused_without_running(
    tiny_benchmark, tmp_path: Path, overrides: list[str], where: str
) -> None:
    """``<cache>/models/<m>/<key>.partial/<where>``, where a killed fit's resume.ckpt lies: the next fit
    refuses it in one line naming it (read with weights_only=True), and the pickle does not run."""
    from lcdicd_zoo.training import cache_entry, fit_and_publish

    cfg = compose("train", overrides)
    name = "ae_baseline" if "model=ae_baseline" in overrides else "generic_ae"
    ctx = _ctx(tmp_path, {**to_plain(cfg.trainer), "enable_progress_bar": False})
    entry = cache_entry(instantiate(cfg[name]), tiny_benchmark, ctx)
    marker = tmp_path / "ran"
    path = plant(entry.partial / where, marker, "resume")
    with pytest.raises(UserError, match="refused as a resume checkpoint: it holds a pickled object") as exc:
        fit_and_publish(instantiate(cfg[name]), tiny_benchmark, ctx, tmp_path / "run")
    assert_refused(exc, path, marker)
    assert "(io.open)" in str(exc.value) and not entry.folder.exists()


def test_every_checkpoint_a_fit_writes_loads_with_weights_only(tiny_benchmark, tmp_path: Path) -> None:
    """What a resume needs is stored as tensors and plain values: every .ckpt of a finished fit (best,
    last, resume) loads with weights_only=True, and the hyperparameters (pickled classes) are not in it."""
    from lcdicd_zoo.training import fit_and_publish

    overrides = ["generic_ae.module.net.channels=[16,8,8]", "generic_ae.module.net.input_size=[32,32]",
                 "generic_ae.batch_size=4", "generic_ae.max_epochs=1"]  # fmt: skip
    cfg = compose("train", overrides)
    ctx = _ctx(tmp_path, {**to_plain(cfg.trainer), "enable_progress_bar": False})
    fit_and_publish(instantiate(cfg.generic_ae), tiny_benchmark, ctx, tmp_path / "run")
    ckpts = sorted((tmp_path / "run" / "checkpoints").glob("*.ckpt"))
    assert {p.name for p in ckpts} >= {"last.ckpt", "resume.ckpt"}
    for p in ckpts:
        ckpt = torch.load(p, weights_only=True)
        assert (
            "hyper_parameters" not in ckpt
            and ckpt["epoch"] == 0
            and "RandomStateCheckpoint" in ckpt["callbacks"]
        )


def test_planted_weights_files_are_refused_without_running(tmp_path: Path) -> None:
    """Each user-path / cache weights reader: the generic AE's and AE baseline's ``model.pt`` and the
    place_net file (load_network_file), ``feature.weights=`` / ``proposal.weights=`` (read_state_dict),
    the bow vocabulary. One line naming the file each, no code run."""
    from lcdicd_zoo.features.torchvision_backbone import read_state_dict
    from lcdicd_zoo.models.bow.trainable import VOCABULARY, BowVocabTrainable
    from lcdicd_zoo.models.generic_ae.weights import load_network
    from lcdicd_zoo.models.place_net.trainable import load_network as load_place_net

    marker = tmp_path / "ran"
    cases = [
        (lambda p: load_network(p), "network", "not a readable weights file"),
        (lambda p: load_place_net(p), "network", "not a readable weights file"),
        (
            lambda p: read_state_dict(p, f"feature.weights={p}"),
            "state_dict",
            "not a readable torch state dict",
        ),
        (lambda p: BowVocabTrainable.load(p.parent), "vocabulary", "not a readable bow vocabulary"),
    ]
    for i, (load, layout, message) in enumerate(cases):
        path = plant(
            tmp_path / str(i) / (VOCABULARY if layout == "vocabulary" else "model.pt"), marker, layout
        )
        with pytest.raises(UserError, match=message) as exc:
            load(path)
        assert_refused(exc, path, marker)


def test_a_planted_map_feature_file_is_refused_without_running(small_benchmark: Path, tmp_path: Path) -> None:
    """The map-feature cache entry with its ``features.pt`` replaced by the pickle and its manifest
    rewritten to match (what a writer of the shared cache could do): verified, then refused on load."""
    from lcdicd_zoo.features.thumbnail import ThumbnailFeature
    from lcdicd_zoo.proposals.grid import Grid5Proposals
    from lcdicd_zoo.retrieval.map_index import map_database

    bench = load_benchmark(small_benchmark)
    cache = str(tmp_path / "cache")
    args = (bench, Grid5Proposals(), ThumbnailFeature(size=(8, 8)))
    assert map_database(*args, cache_dir=cache, progress=False)[1] is False
    (entry,) = (tmp_path / "cache" / "features").glob("map-*")
    fields = {k: v for k, v in read_manifest(entry).items() if k not in ("cache_format", "files")}
    marker = tmp_path / "ran"
    plant(entry / "features.pt", marker, "features")
    write_manifest(entry, fields)
    with pytest.raises(UserError, match="not a readable map-feature file") as exc:
        map_database(*args, cache_dir=cache, progress=False)
    assert_refused(exc, entry / "features.pt", marker)


def test_a_planted_slam_map_is_not_run(slam, tmp_path: Path) -> None:
    """``SLAMMap.load`` of a saved map whose features.pt is the pickle: it raises, and nothing runs
    (how the refusal is worded belongs to the map's own verification)."""
    from lcdicd_zoo.online import SLAMMap

    saved = slam.save(tmp_path / "map")
    marker = tmp_path / "ran"
    plant(saved / "features.pt", marker, "features")
    with pytest.raises(Exception):  # noqa: B017, PT011 - any refusal; the point is that nothing ran
        SLAMMap.load(saved, slam)
    assert not marker.exists()


# -------------------------------------------------------------------------- 3. predict's names


def test_output_names_are_distinct_safe_and_keep_the_relative_path() -> None:
    """Worked by hand: a.png / a.jpg share the stem ``a`` -> the extension is added; ``sub/a.png``
    -> ``sub__a``; ``x.y.png`` -> ``x_y`` and ``x_y.png`` -> ``x_y`` agree -> ``x_y_png`` twice ->
    the second ``x_y_png_2``; ``A.png`` / ``a.bmp`` agree ignoring case with a.* -> extensions;
    ``map_benchmark.png`` is reserved -> ``map_benchmark_png``; ``...png`` (stem ``..``) -> ``__``;
    ``sp ace/ü.tif`` -> ``sp_ace__ü``."""
    root = Path("/q")
    rels = [
        "A.png",
        "a.bmp",
        "a.jpg",
        "a.png",
        "map_benchmark.png",
        "sp ace/ü.tif",
        "sub/a.png",
        "x.y.png",
        "x_y.png",
        "...png",
    ]
    got = output_names([root / r for r in rels], root)
    assert got == ["A_png", "a_bmp", "a_jpg", "a_png_2", "map_benchmark_png", "sp_ace__ü", "sub__a",
                   "x_y_png", "x_y_png_2", "__"]  # fmt: skip
    assert len({g.casefold() for g in got}) == len(got)
    assert output_names([Path("/else/...png")]) == ["__"] and output_names([Path("/x/q.png")]) == ["q"]
    long = output_names([root / ("n" * 300 + ".png")], root)[0]
    assert len(long) == 109 and long.startswith("n" * 100 + "_")


def test_output_names_on_random_colliding_names() -> None:
    """Random relative paths from a small alphabet (many collisions, dots, spaces, sub-folders): the
    names are distinct ignoring case, none is reserved or starts with a dot, none leaves the run folder."""
    rng = np.random.default_rng(0)
    alphabet = list("aA._ /-")
    root = Path("/q")
    for _ in range(200):
        rels = set()
        while len(rels) < 8:
            stem = "".join(rng.choice(alphabet, size=int(rng.integers(1, 5)))).strip("/")
            rel = f"{stem}.{rng.choice(['png', 'PNG', 'jpg'])}"
            parts = [p for p in rel.split("/") if p]
            if parts and all(p not in (".", "..") for p in parts):
                rels.add("/".join(parts))
        got = output_names([root / r for r in sorted(rels)], root)
        assert len({g.casefold() for g in got}) == len(got)
        for g in got:
            assert (
                g
                and not g.startswith(".")
                and "/" not in g
                and g.casefold() not in ("map_benchmark", "artefacts")
            )
            assert (root / "run" / g).resolve().parent == root / "run"


def _img(path: Path, seed: int) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.random.default_rng(seed).integers(0, 256, (24, 32, 3), dtype=np.uint8))


def test_predict_writes_one_folder_per_query_inside_the_run(tmp_path: Path) -> None:
    """A query folder with a.png and a.jpg (the reported overwrite), a nested sub/a.png and a query
    named map_benchmark.png: four distinct folders, each with its own query's changes.json, all inside
    the run folder; a lone query file named ``...png`` writes ``run/__/``, nothing beside the run."""
    q, m = tmp_path / "q", tmp_path / "m"
    for i, rel in enumerate(["a.png", "a.jpg", "sub/a.png", "map_benchmark.png"]):
        _img(q / rel, i)
    for i in range(3):
        _img(m / f"m{i}.png", 10 + i)
    out = tmp_path / "run"
    result = run_predict(compose("predict", [f"output_dir={out}", "eval.progress=false", "method=random",
                                             f"query={q}", f"map={m}"]))  # fmt: skip
    folders = {Path(r["query"]).relative_to(q).as_posix(): Path(r["folder"]).name for r in result["queries"]}
    assert folders == {
        "a.jpg": "a_jpg",
        "a.png": "a_png",
        "map_benchmark.png": "map_benchmark_png",
        "sub/a.png": "sub__a",
    }
    for rel, name in folders.items():
        assert json.loads((out / name / "changes.json").read_text())["query"] == str(q / rel)
    assert (out / "map_benchmark" / "annotations.json").is_file()

    dots = tmp_path / "lone" / "...png"
    _img(dots, 5)
    before = sorted(p.name for p in tmp_path.iterdir())
    out2 = tmp_path / "lone" / "run"
    run_predict(compose("predict", [f"output_dir={out2}", "eval.progress=false", "method=random",
                                    f"query={dots}", f"map={m}"]))  # fmt: skip
    assert (out2 / "__" / "changes.json").is_file()
    assert sorted(p.name for p in (tmp_path / "lone").iterdir()) == ["...png", "run"]
    assert sorted(p.name for p in tmp_path.iterdir()) == before
