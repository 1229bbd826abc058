# ruff: noqa: E501 - the table of cases reads best one case per line
"""The error contract, walked over a table of bad inputs (format, config, cache): for each one the CLI
exits with status 2, prints one line ``error: ...`` naming the key, file, record or field, prints no
traceback, and writes nothing (no run folder, no cache entry; the stat index of file hashes under
``<cache>/digests/`` is a hash cache and not counted).

The runs are in-process (``lcdicd_zoo.cli.main``), the way ``python -m lcdicd_zoo`` runs them, to keep
the table fast; tests/test_cli.py runs the same entry point in subprocesses.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import torch
from conftest import add_train_pairs, write_small_benchmark
from helpers import run_cli
from test_convert import make_levir

#: small models on the tiny preset: the cache the cache cases damage is built in seconds
SMALL = [
    "data=synthetic_tiny",
    "eval.db_size=all",
    "eval.progress=false",
    "eval.n_overlays=0",
    "eval.pixel_metrics=false",
    "trainer.enable_progress_bar=false",
    "generic_ae.max_epochs=1",
    "generic_ae.module.net.channels=[8,8]",
    "generic_ae.module.net.input_size=[32,32]",
    "ae_baseline.k=2",
    "ae_baseline.budget.kind=epochs",
    "ae_baseline.budget.epochs=1",
    "ae_baseline.init=scratch",
    "ae_baseline.kmeans.n_init=1",
    "ae_baseline.module.net.channels=[8,8]",
    "ae_baseline.module.net.input_size=[32,32]",
]
NO_GPU = not torch.cuda.is_available()


def snapshot(root: Path) -> dict[str, tuple[int, int]]:
    """Every file under ``root`` with (size, mtime), and every folder holding one, less the hash index
    of ``<cache>/digests/``."""
    files = {
        p.relative_to(root): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(root.rglob("*"))
        if p.is_file() and "digests" not in p.relative_to(root).parts
    }
    folders = {parent: (-1, 0) for f in files for parent in f.parents if parent != Path(".")}
    return {str(k): v for k, v in sorted({**files, **folders}.items())}


@dataclass
class Case:
    """One bad input: the command line (``{x}`` filled from the world), what the one line must say, and
    an optional ``setup(world, case_dir)`` that makes the bad file or damages the cache."""

    name: str
    args: list[str]
    says: str
    setup: Callable[[dict, Path], dict] | None = None
    needs_cache: bool = False
    marks: list = field(default_factory=list)


def _bad_folder(edit: Callable[[dict, Path], None]) -> Callable[[dict, Path], dict]:
    def setup(world: dict, case_dir: Path) -> dict:
        root = case_dir / "bench"
        data = write_small_benchmark(root)
        edit(data, root)
        if (root / "annotations.json").exists() and not getattr(edit, "raw", False):
            (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")
        return {"bench": root}

    return setup


def _raw(edit: Callable[[dict, Path], None]) -> Callable[[dict, Path], None]:
    edit.raw = True
    return edit


def _no_queries(data: dict, root: Path) -> None:
    data["images"] = [im for im in data["images"] if im["role"] != "query"]
    data["annotations"], data["pairs"] = [], []


def _set(section: str, index: int, key: str, value: object) -> Callable[[dict, Path], None]:
    return lambda d, root: d[section][index].__setitem__(key, value)


def _train_pair(edit: Callable[[dict], None]) -> Callable[[dict, Path], None]:
    """The small benchmark with its train pairs (conftest.add_train_pairs), train pair 0 edited."""

    def setup(data: dict, root: Path) -> None:
        add_train_pairs(root, data)
        edit(data["train_pairs"][0])

    return setup


def _cached(damage: Callable[[Path], None]) -> Callable[[dict, Path], dict]:
    """A copy of the populated cache with one damage done to it."""

    def setup(world: dict, case_dir: Path) -> dict:
        cache = case_dir / "cache"
        shutil.copytree(world["cache"], cache)
        damage(cache)
        return {"cache": cache}

    return setup


def _one(cache: Path, pattern: str) -> Path:
    hits = sorted(cache.glob(pattern))
    assert hits, pattern
    return hits[0]


def _flip(pattern: str, n: int = 64) -> Callable[[Path], None]:
    def damage(cache: Path) -> None:
        path = _one(cache, pattern)
        data = bytearray(path.read_bytes())
        mid = len(data) // 2
        data[mid : mid + n] = bytes(255 - b for b in data[mid : mid + n])
        path.write_bytes(bytes(data))

    return damage


def _truncate(pattern: str, size: int) -> Callable[[Path], None]:
    return lambda cache: _one(cache, pattern).write_bytes(_one(cache, pattern).read_bytes()[:size])


def _siamese_given_other(world: dict, case_dir: Path) -> dict:
    """The small benchmark and a ``checkpoint`` folder whose model.pt holds a ResNet siamese network's
    weights (its manifest matching them), given to fc_siam_diff."""
    from lcdicd_zoo.models.siamese.torch_model import SiameseResNet
    from lcdicd_zoo.store.digest import sha256_file

    bench = _bad_folder(lambda d, r: None)(world, case_dir)["bench"]
    given = case_dir / "given"
    given.mkdir()
    torch.save({"state_dict": SiameseResNet(stage=1).state_dict()}, given / "model.pt")
    weights = given / "model.pt"
    manifest = {
        "cache_format": 1,
        "weights": "model.pt",
        "files": {"model.pt": {"size": weights.stat().st_size, "sha256": sha256_file(weights)}},
    }
    (given / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
    return {"bench": bench, "given": given}


def _given_damaged(world: dict, case_dir: Path) -> dict:
    given = case_dir / "given"
    shutil.copytree(_one(world["cache"], "models/generic_ae/*/manifest.json").parent, given)
    _flip("model.pt")(given)
    return {"given": given}


def _given_entry(world: dict, case_dir: Path) -> dict:
    """A copy of the world's generic_ae entry: an exported folder trained at 32x32."""
    given = case_dir / "given"
    shutil.copytree(_one(world["cache"], "models/generic_ae/*/manifest.json").parent, given)
    return {"given": given}


REFUSE = [*SMALL, "cache_on_mismatch=refuse", "eval.train_missing=false"]
FOLDER = ["benchmark", "data=folder", "data.root={bench}"]
#: export takes the data, trainer and generic_ae keys of SMALL (it has no eval.*)
EXPORT_SMALL = [o for o in SMALL if o.startswith(("data=", "trainer.", "generic_ae."))]
BASELINES = Path(__file__).resolve().parents[1] / "baselines"  # the shipped cards, only read
NO_PROC = not Path("/proc").is_dir()  # a folder where nothing can be made, even by root
PROC = [pytest.mark.skipif(NO_PROC, reason="no /proc on this machine")]
LIMIT = "is above the limit"


def _src(world: dict, case_dir: Path) -> dict:
    """An (empty) source folder for convert: only its existence counts before the converter runs."""
    (case_dir / "src").mkdir()
    return {"src": case_dir / "src"}


def _levir(edit: Callable[[Path], object]) -> Callable[[dict, Path], dict]:
    """An A/B/label folder with split lists (test_convert.make_levir), edited."""

    def setup(world: dict, case_dir: Path) -> dict:
        make_levir(case_dir / "src")
        edit(case_dir / "src")
        return {"src": case_dir / "src"}

    return setup


def _reuse_without(world: dict, case_dir: Path) -> dict:
    """An earlier leaderboard run whose metrics.json has the rows of no card."""
    for setting in ("simultaneous", "gt_viewpoint"):
        (case_dir / "prev" / setting).mkdir(parents=True)
        (case_dir / "prev" / setting / "metrics.json").write_text('{"methods": {}}')
    return {"prev": case_dir / "prev"}


CASES = [
    # ---------------------------------------------------------------- config: types and ranges
    Case("db_size abc", ["eval", "eval.db_size=abc"], "eval.db_size: expected a positive int or 'all', got 'abc'"),
    Case("db_size float", ["eval", "eval.db_size=10.7"], "eval.db_size: expected a positive int or 'all', got 10.7"),
    Case("db_size zero", ["eval", "eval.db_size=0"], "eval.db_size: expected a positive int or 'all', got 0"),
    Case("db_size bool", ["eval", "eval.db_size=true"], "eval.db_size: expected a positive int or 'all', got True"),
    Case("cell_px 0", ["eval", "eval.cell_px=0"], "eval.cell_px: expected a positive int, got 0"),
    Case("seed abc", ["eval", "seed=abc"], "seed: expected an int in [0, 4294967295], got 'abc'"),
    Case("seed negative", ["eval", "seed=-1"], "seed: expected an int in [0, 4294967295], got -1"),
    Case("device foo", ["eval", "eval.device=foo"], "eval.device: expected cpu, cuda, cuda:<index> or mps, got 'foo'"),
    Case("device cuda", ["eval", "eval.device=cuda"], "eval.device: 'cuda' needs a CUDA GPU",
         marks=[pytest.mark.skipif(not NO_GPU, reason="this machine has a GPU")]),
    Case("n_overlays -1", ["eval", "eval.n_overlays=-1"], "eval.n_overlays: expected a non-negative int, got -1"),
    Case("fractions empty", ["eval", "eval.fractions=[]"], "eval.fractions: expected a non-empty list of numbers in (0, 100], got []"),
    Case("threshold 1.5", ["eval", "eval.thresholds=[0.5,1.5]"], "eval.thresholds[1]: expected a number in (0, 1], got 1.5"),
    Case("mode", ["eval", "eval.mode=area"], "eval.mode: expected one of 'coverage', 'iou', got 'area'"),
    Case("setting", ["eval", "eval.setting=gt"], "eval.setting: expected one of 'simultaneous', 'gt_viewpoint', got 'gt'"),
    Case("recall_at 0", ["eval", "eval.recall_at=[1,0]"], "eval.recall_at[1]: expected a positive int, got 0"),
    Case("max_queries 0", ["eval", "eval.max_queries=0"], "eval.max_queries: expected a positive int or null, got 0"),
    Case("loc_memory -1", ["eval", "eval.loc_memory_mb=-1"], "eval.loc_memory_mb: expected a number in [0, inf], got -1"),
    Case("eval typo", ["eval", "+eval.db_sise=5"], "eval.db_sise: unknown key; eval has cell_px, db_size,"),
    Case("methods empty", ["eval", "methods=[]"], "methods: expected a non-empty list of strings, got []"),
    Case("methods unknown", ["eval", "methods=[lcdicd,nope]"], "methods: unknown method 'nope'; configured: ['ae_baseline', 'aligned_diff', 'cva'"),
    Case("methods twice", ["eval", "methods=[random,random]"], "methods: lists a method twice: ['random', 'random']"),
    Case("gt_reference needs gt", ["eval", "method.ae_baseline.selection=gt_reference"], "method.ae_baseline.selection=gt_reference needs the GT reference"),
    Case("lcdicd w_opr", ["eval", "method.lcdicd.w_opr=-1"], "method.lcdicd.w_opr: expected"),
    Case("unknown key", ["eval", "no_such_key=3"], "Could not override 'no_such_key'. To append to your config use +no_such_key=3"),
    Case("unknown option", ["eval", "data=nope"], "Could not find 'data/nope'"),
    Case("cache_on_mismatch", ["eval", "cache_on_mismatch=maybe"], "cache_on_mismatch: expected one of 'rebuild', 'refuse', got 'maybe'"),
    Case("cache_dir is a file", ["eval", "cache_dir={file}"], "cache_dir: {file} is a file, not a folder"),
    Case("export_dir is a file", ["benchmark", "data.export_dir={file}"], "data.export_dir: {file} is a file, not a folder"),
    Case("export_dir under a file", ["benchmark", "data.export_dir={file}/x"], "data.export_dir: {file}/x cannot be created: {file} is a file"),
    Case("workers 0", ["benchmark", "data.workers=0"], "data.workers: expected a positive int, got 0"),
    Case("generator width", ["benchmark", "data.generator.image_width=-5"], "data.generator.image_width: must be >= 16, got -5"),
    Case("trainer gpu", ["train", "trainer.accelerator=gpu"], "trainer.accelerator: 'gpu' needs a CUDA GPU",
         marks=[pytest.mark.skipif(not NO_GPU, reason="this machine has a GPU")]),
    Case("trainer accelerator", ["train", "trainer.accelerator=quantum"], "trainer.accelerator: expected cpu | gpu | cuda | mps | tpu | auto, got 'quantum'"),
    Case("trainer max_epochs", ["eval", "trainer.max_epochs=3"], "trainer.max_epochs: the epoch budget belongs to the model"),
    Case("trainer devices", ["train", "trainer.devices=0"], "trainer.devices: expected a positive int or one of -1, 'auto' or a non-empty list"),
    Case("trainer precision", ["train", "trainer.precision=8"], "trainer.precision: expected a Lightning precision"),
    Case("trainer reserved", ["train", "+trainer.logger=false"], "trainer.logger is set by lcdicd_zoo itself"),
    Case("max_epochs 0", ["train", "generic_ae.max_epochs=0"], "generic_ae.max_epochs: expected a positive int, got 0"),
    Case("batch_size abc", ["train", "generic_ae.batch_size=abc"], "generic_ae.batch_size: expected a positive int, got 'abc'"),
    Case("val_fraction 1", ["train", "generic_ae.val_fraction=1.0"], "generic_ae.val_fraction: expected a number in [0, 1), got 1.0"),
    Case("input_size", ["train", "generic_ae.module.net.input_size=[100,100]"], "generic_ae.module.net.input_size: [100, 100] must be divisible by 2**len(channels) = 16"),
    Case("kernel even", ["train", "generic_ae.module.net.kernel_size=4"], "generic_ae.module.net.kernel_size: expected an odd positive int, got 4"),
    Case("norm", ["train", "generic_ae.module.net.norm=layer"], "generic_ae.module.net.norm: expected one of 'batch', 'instance', 'group', 'none', got 'layer'"),
    Case("k 0", ["train", "model=ae_baseline", "ae_baseline.k=0"], "ae_baseline.k: expected a positive int, got 0"),
    Case("variant", ["train", "model=ae_baseline", "ae_baseline.variant=both"], "ae_baseline.variant: expected one of 'generic', 'season_specific', got 'both'"),
    Case("model unknown", ["train", "model=nope"], "Could not find 'model/nope'"),
    Case("checkpoint missing", ["eval", "generic_ae.checkpoint={root}/nowhere"], "generic_ae.checkpoint: no folder {root}/nowhere"),
    Case("thumbnail size", ["eval", "feature=thumbnail", "feature.size=[8]"], "feature.size: expected a list of 2 positive ints, got [8]"),
    Case("preview rows", ["benchmark", "preview.n_queries=0"], "preview.n_queries: expected a positive int, got 0"),
    Case("speed sizes", ["speed", "speed.sizes=[100,0]"], "speed.sizes[1]: expected a positive int, got 0"),
    Case("speed device", ["speed", "speed.device=tpu"], "speed.device: expected cpu, cuda, cuda:<index> or mps, got 'tpu'"),
    Case("export out missing", ["export"], "out: required: name the folder to write to, out=/path/to/folder"),
    Case("export out file", ["export", "out={file}"], "out: {file} is a file, not a folder"),
    Case("export opset", ["export", "out={root}/o", "export.opset=11"], "export.opset: expected an int in [16, 20], got 11"),
    Case("list group", ["list", "no_group"], "no config group 'no_group'"),
    # ---------------------------------------------------------------- format: data=folder benchmarks
    Case("folder without root", ["benchmark", "data=folder"], "data.root: required: data=folder needs data.root=/path/to/benchmark"),
    Case("folder missing", ["benchmark", "data=folder", "data.root={root}/none"], "data.root: no folder {root}/none"),
    Case("folder is a file", ["benchmark", "data=folder", "data.root={file}"], "data.root: {file} is a file"),
    Case("no annotations.json", FOLDER, "holds no annotations.json",
         setup=_bad_folder(lambda d, root: (root / "annotations.json").unlink())),
    Case("invalid JSON", FOLDER, "annotations.json: invalid JSON: Expecting",
         setup=_bad_folder(_raw(lambda d, root: (root / "annotations.json").write_text('{"info": ')))),
    Case("not UTF-8", FOLDER, "annotations.json: not UTF-8 text (byte 16: invalid start byte)",
         setup=_bad_folder(_raw(lambda d, root: (root / "annotations.json").write_bytes(b'{"info": {"n": "\xff"}}')))),
    Case("top level list", FOLDER, "annotations.json: top level must be a JSON object",
         setup=_bad_folder(_raw(lambda d, root: (root / "annotations.json").write_text("[]")))),
    Case("version 2", FOLDER, "annotations.json: info.version is '2'; this reader reads versions ['1', '1.0', '1.1', '1.2', '1.3']",
         setup=_bad_folder(lambda d, root: d["info"].__setitem__("version", "2"))),
    Case("file_name missing", FOLDER, "annotations.json: images[0] (id=1), field 'file_name': missing key",
         setup=_bad_folder(lambda d, root: d["images"][0].pop("file_name"))),
    Case("duplicate image id", FOLDER, "images[2] (id=10), field 'id': duplicate image id 10 (also images[1])",
         setup=_bad_folder(_set("images", 2, "id", 10))),
    Case("width string", FOLDER, "images[0] (id=1), field 'width': expected int, got '40'",
         setup=_bad_folder(_set("images", 0, "width", "40"))),
    Case("role", FOLDER, "images[1] (id=10), field 'role': unknown role 'reference'",
         setup=_bad_folder(_set("images", 1, "role", "reference"))),
    Case("bbox outside", FOLDER, "annotations[0] (id=1), field 'bbox': box [2.0, 3.0, 100.0, 8.0] lies outside image 20",
         setup=_bad_folder(_set("annotations", 0, "bbox", [2.0, 3.0, 100.0, 8.0]))),
    Case("bbox huge", FOLDER, "annotations[0] (id=1), field 'bbox': number too large",
         setup=_bad_folder(_set("annotations", 0, "bbox", [10**400, 0, 1, 1]))),
    Case("change kind", FOLDER, "annotations[1] (id=2), field 'change': unknown change kind 'moved'",
         setup=_bad_folder(_set("annotations", 1, "change", "moved"))),
    Case("change null on a query", FOLDER, "annotations[1] (id=2), field 'change': image 20 is a query: its annotations need a change kind",
         setup=_bad_folder(_set("annotations", 1, "change", None))),
    Case("change kind on a train image", FOLDER, "annotations[0] (id=1), field 'change': image 1 is a train image: its annotations are object boxes with change null, got 'appeared'",
         setup=_bad_folder(_set("annotations", 0, "image_id", 1))),
    Case("detector DEFAULT offline", ["eval", *SMALL, "methods=[lcdicd]", "proposal=detector", "proposal.architecture=fasterrcnn_mobilenet_v3_large_320_fpn", "proposal.weights=DEFAULT"], "proposal.weights=DEFAULT: torchvision could not download https://download.pytorch.org/models/fasterrcnn_mobilenet_v3_large_320_fpn",
         setup=_cached(lambda c: None), needs_cache=True),
    Case("detector weights missing", ["eval", *SMALL, "methods=[lcdicd]", "proposal=detector", "proposal.weights={root}/none.pt"], "proposal.weights={root}/none.pt: no such file", setup=_cached(lambda c: None), needs_cache=True),
    Case("detector null needs own net", ["eval", *SMALL, "methods=[lcdicd]", "proposal=detector", "proposal.architecture=fcos_resnet50_fpn"], "proposal.weights=null trains proposal_net; proposal.architecture=fcos_resnet50_fpn needs proposal.weights=DEFAULT", setup=_cached(lambda c: None), needs_cache=True),
    Case("detector top_k", ["eval", "proposal=detector", "proposal.top_k=-1"], "proposal.top_k: expected a non-negative int, got -1"),
    Case("proposal_net input_size", ["train", "model=proposal_net", "proposal_net.module.net.input_size=[100,100]"], "proposal_net.module.net.input_size: [100, 100] must be divisible by 2**len(channels) = 16"),
    Case("train pair to a map image", FOLDER, "train_pairs[0] (id=1), field 'reference_id': image 10 has role 'map'; a train pair joins two 'train' images",
         setup=_bad_folder(_train_pair(lambda tp: tp.__setitem__("reference_id", 10)))),
    Case("train pair of two sizes", FOLDER, "train_pairs[0] (id=1), field 'reference_id': image 3 is 20x10, the query 1 40x30",
         setup=_bad_folder(_train_pair(lambda tp: tp.__setitem__("reference_id", 3)))),
    Case("train pair segmentation outside its box", FOLDER, "train_pairs[0] (id=1), changes[1] (id=2), field 'segmentation': its pixels span columns 21..23, rows 10..11, outside the bbox [20.0, 10.0, 2.0, 5.0]",
         setup=_bad_folder(_train_pair(lambda tp: tp["changes"][1].__setitem__("bbox", [20, 10, 2, 5])))),
    Case("siamese eval without train pairs", ["eval", "data=folder", "data.root={bench}", "eval.db_size=all", "methods=[fc_siam_diff]"],
         "{bench}: no train pairs (format 1.3 'train_pairs': two train images and their changes) for fc_siam_diff to learn from",
         setup=_bad_folder(lambda d, r: None)),
    Case("siamese train without train pairs", ["train", "model=siam_resnet", "data=folder", "data.root={bench}"],
         "{bench}: no train pairs (format 1.3 'train_pairs': two train images and their changes) for siam_resnet to learn from",
         setup=_bad_folder(lambda d, r: None)),
    Case("siamese weights of another architecture", ["eval", "data=folder", "data.root={bench}", "eval.db_size=all", "methods=[fc_siam_diff]", "fc_siam_diff.checkpoint={given}"],
         "model.pt: does not fit fc_siam_diff.module.net",
         setup=_siamese_given_other),
    Case("pair to a query", FOLDER, "pairs[0], field 'reference_id': image 21 has role 'query', expected 'map'",
         setup=_bad_folder(_set("pairs", 0, "reference_id", 21))),
    Case("query without pair", FOLDER, "images id=21: query image has no entry in 'pairs'",
         setup=_bad_folder(lambda d, root: d["pairs"].pop())),
    Case("image missing", FOLDER, "img/map_1.png: image file missing",
         setup=_bad_folder(lambda d, root: (root / "img" / "map_1.png").unlink())),
    Case("image undecodable", FOLDER, "img/map_1.png: image file cannot be decoded",
         setup=_bad_folder(lambda d, root: (root / "img" / "map_1.png").write_bytes(b"not a png"))),
    Case("image size", FOLDER, "images id=11 ('img/map_1.png'), fields 'width'/'height': declared 41x30, file is 40x30",
         setup=_bad_folder(_set("images", 2, "width", 41))),
    Case("eval without queries", ["eval", "data=folder", "data.root={bench}", "methods=[random]"], "the benchmark has no query images to evaluate",
         setup=_bad_folder(_no_queries)),
    Case("export_dir is root", [*FOLDER, "data.export_dir={bench}"], "data.export_dir: the same folder as data.root",
         setup=_bad_folder(lambda d, root: None)),
    # ---------------------------------------------------------------- cache: damaged entries, refused
    Case("model.pt flipped", ["eval", *REFUSE, "methods=[lcdicd]"], "generic_ae/{key} is damaged (model.pt: content differs from the manifest (sha256)); cache_on_mismatch=refuse",
         setup=_cached(_flip("models/generic_ae/*/model.pt")), needs_cache=True),
    Case("damaged, train_missing=false", ["eval", *SMALL, "eval.train_missing=false", "methods=[lcdicd]"], "no usable generic_ae trained for this benchmark and config ({cache}/models/generic_ae/{key} is damaged: model.pt: content differs",
         setup=_cached(_flip("models/generic_ae/*/model.pt")), needs_cache=True),
    Case("model.pt truncated", ["eval", *REFUSE, "methods=[lcdicd]"], "is damaged (model.pt: 100 bytes, the manifest records",
         setup=_cached(_truncate("models/generic_ae/*/model.pt", 100)), needs_cache=True),
    Case("model.pt empty", ["eval", *REFUSE, "methods=[lcdicd]"], "is damaged (model.pt: 0 bytes, the manifest records",
         setup=_cached(_truncate("models/generic_ae/*/model.pt", 0)), needs_cache=True),
    Case("manifest invalid", ["eval", *REFUSE, "methods=[ae_baseline]"], "is damaged (manifest.json is not valid JSON (JSONDecodeError))",
         setup=_cached(lambda c: _one(c, "models/ae_baseline/*/manifest.json").write_text("{")), needs_cache=True),
    Case("cluster file missing", ["eval", *REFUSE, "methods=[ae_baseline]"], "is damaged (clusters/all_01.pt: file missing)",
         setup=_cached(lambda c: _one(c, "models/ae_baseline/*/clusters/all_01.pt").unlink()), needs_cache=True),
    Case("map features truncated", ["eval", *REFUSE, "methods=[lcdicd]"], "is damaged (features.pt: 1000 bytes, the manifest records",
         setup=_cached(_truncate("features/map-*/features.pt", 1000)), needs_cache=True),
    Case("map features flipped", ["eval", *REFUSE, "methods=[lcdicd]"], "features/map-{key} is damaged (features.pt: content differs",
         setup=_cached(_flip("features/map-*/features.pt")), needs_cache=True),
    Case("benchmark image changed", ["eval", *REFUSE, "methods=[random]"], "synthetic/tiny-{key} is damaged (images/route/p00000_",
         setup=_cached(_flip("synthetic/tiny-*/images/route/p00000_*.png", 8)), needs_cache=True),
    Case("benchmark annotations", ["eval", *REFUSE, "methods=[random]"], "is damaged (annotations.json: content differs from the manifest (sha256))",
         setup=_cached(_flip("synthetic/tiny-*/annotations.json", 1)), needs_cache=True),
    # ---------------------------------------------------------------- issue 23: built components (_target_)
    Case("converter bad value", ["convert", "pairs", "{src}", "{root}/out", "converter.mask_rule=bad"], "converter.mask_rule: expected one of 'nonzero', 'white', 'black', got 'bad'", setup=_src),
    Case("converter unknown key", ["convert", "pairs", "{src}", "{root}/out", "+converter.foo=1"], "converter.foo: unknown key; PairsConverter takes mask_rule, category, t0, t1, mask, missing_mask", setup=_src),
    Case("converter missing_mask", ["convert", "pairs", "{src}", "{root}/out", "converter.missing_mask=maybe"], "converter.missing_mask: expected one of 'error', 'skip', got 'maybe'", setup=_src),
    # ---------------------------------------------------------------- issue 25: layouts people have
    Case("pairs no known layout", ["convert", "pairs", "{src}", "{root}/out"], "{src}: no known pair layout: found folders ['A/', 'B/', 'gt/', 'list/']; expected t0/t1/mask, A/B/label, im1/im2/label",
         setup=_levir(lambda s: (s / "label").rename(s / "gt"))),
    Case("pairs list names a missing file", ["convert", "pairs", "{src}", "{root}/out"], "{src}/list/train.txt: line 2: 'p3.png' names no image of {src}/A/",
         setup=_levir(lambda s: [(s / d / "p3.png").unlink() for d in ("A", "B", "label")])),
    Case("pairs missing partner image", ["convert", "pairs", "{src}", "{root}/out", "converter.missing_mask=skip"], "{src}/A/p2.png: no partner: expected {src}/B/p2.<ext>",
         setup=_levir(lambda s: (s / "B" / "p2.png").unlink())),
    Case("pcd fold", ["convert", "pcd", "{src}", "{root}/out", "converter.fold=9"], "converter.fold: expected an int in [0, 4] or null, got 9", setup=_src),
    Case("index unknown key", ["eval", "index=exact", "+index.foo=1"], "index.foo: unknown key; ExactIndex takes chunk_entries"),
    Case("index bad value", ["eval", "index=faiss_ivf", "index.kind=nope"], "index.kind: expected one of 'flat', 'ivf', 'ivfpq', 'hnsw', got 'nope'"),
    Case("optimiser lr", ["train", "generic_ae.module.optimizer.lr=-1"], "generic_ae.module.optimizer.lr: Invalid learning rate: -1"),
    Case("optimiser unknown key", ["train", "+generic_ae.module.optimizer.foo=3"], "generic_ae.module.optimizer.foo: unknown key; Adam takes params, lr,"),
    Case("optimiser of ae_baseline", ["eval", "ae_baseline.module.optimizer.weight_decay=-1"], "ae_baseline.module.optimizer.weight_decay: Invalid weight_decay value: -1"),
    Case("scheduler unknown key", ["train", "+generic_ae.module.scheduler.foo=3"], "generic_ae.module.scheduler.foo: unknown key; CosineAnnealingLR takes optimizer, T_max"),
    Case("optimiser not importable", ["train", "generic_ae.module.optimizer._target_=torch.optim.Nope"], "generic_ae.module.optimizer._target_: cannot import 'torch.optim.Nope'"),
    Case("place_net loss unknown key", ["train", "model=place_net", "+place_net.module.loss.foo=1"], "place_net.module.loss.foo: "),
    Case("method unknown key", ["eval", "methods=[pixel_diff]", "+method.pixel_diff.foo=3"], "method.pixel_diff.foo: unknown key; PixelDiffDetector takes"),
    # ---------------------------------------------------------------- issue 23: paths checked up front
    Case("export out unwritable", ["export", "out=/proc/lcdicd_zoo_x"], "out: /proc/lcdicd_zoo_x cannot be written: /proc: ", marks=PROC),
    Case("cache_dir unwritable", ["eval", "cache_dir=/proc/lcdicd_zoo_x/c"], "cache_dir: /proc/lcdicd_zoo_x/c cannot be written: /proc: ", marks=PROC),
    Case("export_dir unwritable", ["benchmark", "data.export_dir=/proc/lcdicd_zoo_x"], "data.export_dir: /proc/lcdicd_zoo_x cannot be written: /proc: ", marks=PROC),
    Case("convert dst unwritable", ["convert", "pairs", "{src}", "/proc/lcdicd_zoo_x/out"], "convert.dst: /proc/lcdicd_zoo_x/out cannot be written: /proc: ", setup=_src, marks=PROC),
    Case("convert dst under a file", ["convert", "pairs", "{src}", "{file}/out"], "convert.dst: {file}/out cannot be created: {file} is a file", setup=_src),
    Case("convert src missing", ["convert", "pairs", "{root}/nowhere", "{root}/out"], "convert.src: no folder {root}/nowhere"),
    # ---------------------------------------------------------------- issue 23: sizes a user types
    Case("generator width huge", ["benchmark", "data.generator.image_width=100000"], "data.generator.image_width: must be <= 8192, got 100000"),
    Case("generator places huge", ["benchmark", "data.generator.n_route_places=10000000"], "data.generator.n_route_places: must be <= 100000, got 10000000"),
    Case("speed sizes huge", ["speed", "speed.sizes=[100,100000000]"], f"speed.sizes[1]: 100000000 {LIMIT} 10000000"),
    Case("speed memory", ["speed", "speed.sizes=[10000000]"], "speed.sizes: 10000000 images x 6 parts x 4096 dims of float32 features take 916 GiB, above the 64 GiB"),
    Case("speed width huge", ["speed", "speed.width=100000"], f"speed.width: 100000 {LIMIT} 8192"),
    Case("db_size huge", ["eval", "eval.db_size=20000000"], f"eval.db_size: 20000000 {LIMIT} 10000000"),
    Case("input_size huge", ["train", "generic_ae.module.net.input_size=[16384,16384]"], f"generic_ae.module.net.input_size[0]: 16384 {LIMIT} 8192"),
    Case("channels huge", ["train", "generic_ae.module.net.channels=[100000]"], f"generic_ae.module.net.channels[0]: 100000 {LIMIT} 4096"),
    Case("k huge", ["train", "model=ae_baseline", "ae_baseline.k=5000"], f"ae_baseline.k: 5000 {LIMIT} 1000"),
    Case("ae_baseline.k above the map", ["eval", *SMALL, "methods=[ae_baseline]", "ae_baseline.init=shared", "ae_baseline.k=60"], "ae_baseline.k=60 clusters but only 44 map (all) images to cluster; lower ae_baseline.k",
         setup=_cached(lambda c: None), needs_cache=True),
    # ---------------------------------------------------------------- issue 23: leaderboard, zoo, predict
    Case("leaderboard root missing", ["leaderboard", "leaderboard.root={root}/none"], "leaderboard.root: no folder {root}/none"),
    Case("leaderboard cards unknown", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.cards=[nope]"], "leaderboard.cards: no card ['nope'] under"),
    Case("leaderboard settings", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.settings=[both]"], "leaderboard.settings[0]: expected one of 'simultaneous', 'gt_viewpoint', got 'both'"),
    Case("leaderboard settings twice", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.settings=[gt_viewpoint,gt_viewpoint]"], "leaderboard.settings: lists a value twice"),
    Case("leaderboard sort_by abc", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.sort_by=[abc,0.5]"], "leaderboard.sort_by[0]: expected a number, got 'abc'"),
    Case("leaderboard sort_by not evaluated", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.sort_by=[33,0.5]"], "leaderboard.sort_by: X = 33 is not one of eval.fractions"),
    Case("leaderboard reuse missing", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.reuse={root}/none"], "leaderboard.reuse: no folder {root}/none"),
    Case("eval threads negative", ["eval", "eval.threads=-1"], "eval.threads: expected a non-negative int, got -1"),
    Case("registration estimator unknown", ["eval", "methods=[aligned_diff]", "registration.estimator=lmeds"],
         "registration.estimator: expected one of 'ransac', 'magsac', got 'lmeds'"),
    Case("leaderboard retrieval option without its training data",
         ["leaderboard", f"leaderboard.root={BASELINES}", "data=folder", "data.root={bench}", "eval.db_size=all",
          "leaderboard.cards=[pixel_diff]", "leaderboard.retrieval_table.options={{place: ['feature=place_net']}}"],
         "leaderboard.retrieval_table: card pixel_diff cannot use option place (feature=place_net): its feature "
         "PlaceNetFeature learns from train images of a place seen twice, or train pairs, which it lacks ({bench})",
         setup=_bad_folder(lambda d, root: None)),
    Case("leaderboard retrieval option for a card without retrieval",
         ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.cards=[random]",
          "leaderboard.retrieval_table.cards=[random]", "leaderboard.retrieval_table.options={{g: ['retrieval=global']}}"],
         "leaderboard.retrieval_table: card random cannot use option g: its method has no retrieval step"),
    Case("leaderboard retrieval option not a list",
         ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.retrieval_table.options={{g: 3}}"],
         "leaderboard.retrieval_table.options.g: expected a list of overrides, got 3"),
    Case("leaderboard reuse without metrics", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.reuse={root}"], "leaderboard.reuse: {root}/simultaneous/metrics.json does not exist"),
    Case("leaderboard reuse without rows", ["leaderboard", f"leaderboard.root={BASELINES}", "leaderboard.cards=[random]", "leaderboard.reuse={prev}"], "leaderboard.reuse: {prev}/simultaneous/metrics.json has no results of ['ae_baseline',", setup=_reuse_without),
    Case("zoo root missing", ["zoo", "zoo.root={root}/none"], "zoo.root: no folder {root}/none"),
    Case("zoo cards unknown", ["zoo", f"zoo.root={BASELINES}", "zoo.cards=[nope]"], "zoo.cards: no card ['nope'] under"),
    Case("predict without query", ["predict"], "query: required: name an image or a folder of images, query=/path"),
    Case("predict without map", ["predict", "query={file}"], "map: required: name a folder of images or a benchmark, map=/path"),
    Case("predict query missing", ["predict", "query={root}/none.png", "map={root}"], "query: no file or folder {root}/none.png"),
    Case("predict map a file", ["predict", "query={file}", "map={file}"], "map: {file} is a file, not a folder"),
    Case("predict tau", ["predict", "query={file}", "map={root}", "predict.tau=1.5"], "predict.tau: expected a number in [0, 1], got 1.5"),
    Case("predict tau negative", ["predict", "query={file}", "map={root}", "predict.tau=-0.1"], "predict.tau: expected a number in [0, 1], got -0.1"),
    Case("predict device cuda", ["predict", "query={file}", "map={root}", "eval.device=cuda"], "eval.device: 'cuda' needs a CUDA GPU",
         marks=[pytest.mark.skipif(not NO_GPU, reason="this machine has a GPU")]),
    Case("predict method key", ["predict", "query={file}", "map={root}", "method=random", "+method.foo=1"], "method.foo: unknown key; RandomDetector takes seed"),
    Case("built during the run", ["predict", "query={file}", "map={root}", "method=random", "method._target_=mypkg.nope.Detector"], "method: cannot be built: ImportError: Error loading 'mypkg.nope.Detector'"),
    Case("export train_missing names its key", ["export", *EXPORT_SMALL, "model=generic_ae", "out={root}/o", "export.train_missing=false", "generic_ae.max_epochs=2"], "or allow export.train_missing=true",
         setup=_cached(lambda c: None), needs_cache=True),
    # ---------------------------------------------------------------- issue 25: transfer sources
    Case("transfer source missing", ["eval", "methods=[lcdicd]", "generic_ae.checkpoint=synthetic/nope"], "generic_ae.checkpoint: no exported model folder, benchmark folder or cached benchmark of that name"),
    Case("cross-domain source missing", ["eval", "train_data=synthetic/nope"], "train_data: no benchmark folder or cached benchmark of that name (cached benchmarks in {cache}: [])"),
    Case("transfer source without its model", ["eval", *SMALL, "methods=[lcdicd]", "generic_ae.checkpoint=synthetic/tiny", "generic_ae.max_epochs=2"], "generic_ae.checkpoint=synthetic/tiny: no generic_ae trained on {cache}/synthetic/tiny-{key} with this run's generic_ae.*, seed and trainer",
         setup=_cached(lambda c: None), needs_cache=True),
    Case("transfer another input size", ["eval", *SMALL, "methods=[lcdicd]", "generic_ae.checkpoint={given}", "generic_ae.module.net.input_size=[48,48]"], "{given}: network does not match generic_ae.module.net in the config (trained at input_size [32, 32], dim",
         setup=lambda w, d: {**_cached(lambda c: None)(w, d), **_given_entry(w, d)}, needs_cache=True),
    Case("given checkpoint damaged", ["eval", *SMALL, "methods=[lcdicd]", "generic_ae.checkpoint={given}"], "generic_ae.checkpoint={given}: damaged (model.pt: content differs from the manifest (sha256))",
         setup=lambda w, d: {**_cached(lambda c: None)(w, d), **_given_damaged(w, d)}, needs_cache=True),
]  # fmt: skip


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A plain file, and a cache populated by one small eval (benchmark, both models, map features)."""
    root = tmp_path_factory.mktemp("world")
    (root / "a_file").write_text("not a folder")
    cache, work = root / "cache", root / "work"
    work.mkdir()
    mp = pytest.MonkeyPatch()
    try:
        code, text = run_cli(["eval", *SMALL, "methods=[lcdicd,ae_baseline]"], work, mp, cache)
    finally:
        mp.undo()
    assert code == 0, text[-3000:]
    return {"root": root, "file": root / "a_file", "cache": cache, "text": text}


def test_eval_progress_false_hides_the_ae_baselines_cluster_bar(world: dict) -> None:
    """The world's eval trained the AE baseline's 2 cluster AEs with eval.progress=false: no tqdm bar
    ("ae_baseline: 2 cluster AEs") in its output (before issue 23 the bar ignored the key)."""
    assert "ae_baseline" in world["text"] and "cluster AEs" not in world["text"]


def test_the_table_has_at_least_40_bad_inputs() -> None:
    assert len(CASES) >= 40 and len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", [pytest.param(c, id=c.name, marks=c.marks) for c in CASES])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    case: Case, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
) -> None:
    world = request.getfixturevalue("world") if case.needs_cache else {
        "root": tmp_path, "file": tmp_path / "a_file"}  # fmt: skip
    if not case.needs_cache:
        world["file"].write_text("not a folder")
    places = {"root": tmp_path, "file": world["file"], "cache": tmp_path / "cache"}
    if case.setup is not None:
        places.update(case.setup(world, tmp_path))
    args = [a.format(**places) for a in case.args]
    (tmp_path / "work").mkdir()
    # an empty torch hub cache outside the snapshot: proposal.weights=DEFAULT finds no file there, and
    # this machine has no internet to download one
    monkeypatch.setenv("TORCH_HOME", str(tmp_path.parent / f"{tmp_path.name}_torch_home"))
    before = snapshot(tmp_path)
    code, text = run_cli(args, tmp_path / "work", monkeypatch, places["cache"])
    parts = case.says.format(**places, key="\0").split("\0")  # {key}: an entry's hash, any
    lines = [ln for ln in text.splitlines() if ln.startswith("error: ")]
    assert code == 2, text[-3000:]
    assert "Traceback" not in text, text[-3000:]
    assert len(lines) == 1, text[-3000:]
    at = 0
    for part in parts:
        assert part in lines[0][at:], (lines[0], parts)
        at = lines[0].index(part, at) + len(part)
    assert snapshot(tmp_path) == before, "something was written"


def test_a_benchmark_without_queries_is_summarised_without_a_preview(tmp_path: Path, monkeypatch) -> None:
    """Not an error for ``benchmark`` (a map-only folder is valid format v1): the summary, no preview
    sheet and no traceback (before, the preview raised after the summary was printed)."""
    places = _bad_folder(_no_queries)({}, tmp_path)
    code, text = run_cli(["benchmark", "data=folder", f"data.root={places['bench']}", f"hydra.run.dir={tmp_path / 'run'}"],
                         tmp_path, monkeypatch, tmp_path / "cache")  # fmt: skip
    assert code == 0 and "Traceback" not in text, text[-2000:]
    assert "preview sheet: none written (the benchmark has no query images)" in text
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        ".hydra",
        "benchmark.log",
        "summary.json",
        "summary.md",
    ]
