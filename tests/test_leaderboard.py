"""``leaderboard``: every card's method in one eval run per setting, one sorted table, a figure, the index."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from lcdicd_zoo.zoo import load_cards
from lcdicd_zoo.zoo.leaderboard import (
    INDEX_END,
    INDEX_START,
    front_of,
    is_oracle,
    leaderboard_table,
    pareto_front,
    retrieval_table,
    write_index,
)

ROOT = Path(__file__).resolve().parents[1]


def test_leaderboard_runs_cards_together_in_both_settings(tmp_path: Path) -> None:
    """Three cards on the tiny preset (4 queries): one eval per setting with all three methods, rows
    sorted by top-20 % at θ = 0.5 (the oracle first), LCD R@1 only for the retrieving card in the
    simultaneous setting; the run's overrides reach the cards (feature=thumbnail in pixel_diff's
    retrieval); the tiny data is not the cards' benchmark, so the index is left alone; then the index
    written from the same runs holds both tables and the figure."""
    root = tmp_path / "baselines"
    shutil.copytree(ROOT / "baselines", root)
    before = (root / "README.md").read_text()
    png = root / "leaderboard.png"
    figure = png.read_bytes() if png.exists() else None
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "leaderboard", f"leaderboard.root={root}",
         "leaderboard.cards=[random,oracle,pixel_diff]", "data=synthetic_tiny", "eval.db_size=all",
         "eval.max_queries=4", "eval.progress=false", "eval.n_overlays=0", "feature=thumbnail",
         f"hydra.run.dir={out}"],
        cwd=tmp_path, env={**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")},
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    assert (root / "README.md").read_text() == before
    assert (png.read_bytes() if png.exists() else None) == figure  # the index's figure left alone too
    oracle = "oracle/metafile.yml"
    assert (root / oracle).read_bytes() == (ROOT / "baselines" / oracle).read_bytes()  # cards untouched too
    runs = {s: json.loads((out / s / "metrics.json").read_text()) for s in ("simultaneous", "gt_viewpoint")}
    for setting, metrics in runs.items():
        assert metrics["protocol"]["setting"] == setting and list(metrics["methods"]) == [
            "oracle",
            "pixel_diff",
            "random",
        ]
        assert metrics["config"]["method"]["pixel_diff"]["retrieval"]["feature"]["_target_"].endswith(
            "ThumbnailFeature"
        )
    cards = {c.name: c for c in load_cards(root)}
    tables = [leaderboard_table(runs[s], cards, (20, 0.5), links=True) for s in runs]
    sim, gt = tables
    assert sim.rows[0][0] == "[oracle](oracle/README.md)" and sim.rows[0][4] == 100.0
    assert sim.columns[4] == "top-20% cov>=50%" and [r[4] for r in sim.rows] == sorted(
        (r[4] for r in sim.rows), reverse=True
    )
    lcd = {r[0]: r[9] for r in sim.rows}
    assert lcd["[random](random/README.md)"] == "-" and isinstance(
        lcd["[pixel_diff](pixel_diff/README.md)"], float
    )
    assert all(r[9] == "-" for r in gt.rows)  # no retrieval when the GT reference is given
    text = (out / "leaderboard.md").read_text()
    assert (
        "simultaneous setting" in text
        and "gt_viewpoint setting" in text
        and (out / "leaderboard.png").stat().st_size
        and (out / "pareto.png").stat().st_size
    )
    column = sim.columns.index("on the front")
    on = {r[0]: r[column] for r in sim.rows}
    assert on["[oracle](oracle/README.md)"] == ""  # an oracle is never on the front
    assert "yes" in on.values() and set(on.values()) <= {"yes", ""}
    index = write_index(root, tables, "leaderboard.png", "Command: test")
    written = index.read_text()
    assert written.count(INDEX_START) == 1 and written.count(INDEX_END) == 1
    assert "gt_viewpoint setting" in written and "![leaderboard](leaderboard.png)" in written
    assert written.startswith(before.split("<!-- index:start")[0])  # the hand-written head is kept


def test_cards_are_written_from_the_leaderboard_runs(tmp_path: Path) -> None:
    """``write_cards``: one Results entry per setting with that run's numbers, the leaderboard command
    (without ``cache_dir``), the method's own seconds summed over the runs (2 + 3 + 1 + 0.5 per run,
    two runs = 13.0), and a README block with one table per setting."""
    import yaml

    from lcdicd_zoo.commands.leaderboard import leaderboard_command, write_cards
    from lcdicd_zoo.zoo import RESULTS_START

    root = tmp_path / "baselines"
    shutil.copytree(ROOT / "baselines", root)
    (card,) = load_cards(root, ["random"])

    def run(setting: str, auroc: float) -> dict:
        method = {
            "topx": {"mode": "coverage", "accuracy": {"20": {"0.5": 12.5}}},
            "lcd": None,
            "pixels": {"auroc": auroc, "ap": 0.1},
            "timings": {"prepare_s": 2.0, "image_load_s": 3.0, "predict_s": 1.0, "protocol_s": 0.5,
                        "predict_ms_per_query": 4.0},
        }  # fmt: skip
        env = {"cpu_count": 2, "processor": "cpu", "machine": "x86_64", "cuda": None, "packages": {}}
        protocol = {"setting": setting, "db_size": 100, "n_hypotheses": 10, "cell_px": 10, "mode": "coverage"}
        return {"methods": {"random": method}, "environment": env, "protocol": protocol,
                "benchmark": {"name": "b", "n_queries": 4, "n_objects": 9}}  # fmt: skip

    command = leaderboard_command(["cache_dir=/tmp/c", "data=synthetic_tiny"])
    assert command == "python -m lcdicd_zoo leaderboard data=synthetic_tiny"
    write_cards([card], [run("simultaneous", 0.5), run("gt_viewpoint", 0.75)], command)
    model = yaml.safe_load((root / "random" / "metafile.yml").read_text())["Models"][0]
    assert [r["Protocol"]["setting"] for r in model["Results"]] == ["simultaneous", "gt_viewpoint"]
    assert [r["Metrics"]["pixel AUROC"] for r in model["Results"]] == [0.5, 0.75]
    assert model["Metadata"]["Command"] == command and model["Metadata"]["Run time (s)"] == 13.0
    block = (root / "random" / "README.md").read_text().split(RESULTS_START)[1]
    assert "simultaneous setting" in block and "gt_viewpoint setting" in block


def _run(methods: dict, setting: str = "simultaneous") -> dict:
    return {
        "protocol": {"setting": setting, "db_size": 10},
        "seed": 0,
        "benchmark": {"name": "toy", "n_queries": 3, "n_objects": 4, "root": "/a"},
        "methods": {m: {"value": v} for m, v in methods.items()},
    }


def test_reuse_takes_the_other_cards_rows_from_a_previous_run(tmp_path: Path) -> None:
    """Rerun `b` alone: `a` and `c` come from the previous run, `b` from this one, in card order; each
    reused row's origin is the previous run's folder. Then rerun `c` reusing that merged run: `a` keeps
    its first origin, `b` comes from the merged run, `c` from the new one."""
    from lcdicd_zoo.commands.leaderboard import merge_previous
    from lcdicd_zoo.errors import ConfigError

    prev = tmp_path / "metrics.json"
    prev.write_text(json.dumps(_run({"a": 1, "b": 2, "c": 3})), encoding="utf-8")
    merged = merge_previous(_run({"b": 20}), prev, ["a", "b", "c"])
    assert merged["methods"] == {"a": {"value": 1}, "b": {"value": 20}, "c": {"value": 3}}
    assert merged["reused"] == {"from": str(prev), "methods": ["a", "c"],
                                "origin": {"a": str(tmp_path), "c": str(tmp_path)}}  # fmt: skip
    later = tmp_path / "later"  # a rerun of c reusing that merged run: a keeps its first origin
    later.mkdir()
    (later / "metrics.json").write_text(json.dumps(merged), encoding="utf-8")
    again = merge_previous(_run({"c": 30}), later / "metrics.json", ["a", "b", "c"])
    assert again["methods"] == {"a": {"value": 1}, "b": {"value": 20}, "c": {"value": 30}}
    assert again["reused"]["origin"] == {"a": str(tmp_path), "b": str(later)}
    with pytest.raises(ConfigError, match="has no results of"):
        merge_previous(_run({"b": 20}), prev, ["a", "b", "d"])
    with pytest.raises(ConfigError, match="its protocol differs"):
        merge_previous(_run({"b": 20}, setting="gt_viewpoint"), prev, ["a", "b"])
    other = _run({"b": 20})
    other["benchmark"]["n_objects"] = 5
    with pytest.raises(ConfigError, match="its benchmark n_objects differs"):
        merge_previous(other, prev, ["a", "b"])
    with pytest.raises(ConfigError, match="does not exist"):
        merge_previous(_run({"b": 20}), tmp_path / "none.json", ["b"])


def test_two_cards_can_run_one_method_in_two_configurations(tmp_path: Path) -> None:
    """A card whose ``Models[0].Method`` names another card's method (as ``lcdicd_best`` runs
    ``lcdicd``) gets its own row, keyed by its card name: here ``random_twice`` runs ``random`` from
    the same experiment, so both rows exist and are equal; a card whose ``Name`` is not its folder is
    refused."""
    import yaml

    from lcdicd_zoo.errors import UserError

    root = tmp_path / "baselines"  # two cards only: a reuse needs every card's row
    shutil.copytree(ROOT / "baselines" / "random", root / "random")
    meta = yaml.safe_load((root / "random" / "metafile.yml").read_text())
    meta["Models"][0].update({"Name": "random_twice", "Method": "random"})
    (root / "random_twice").mkdir()
    (root / "random_twice" / "metafile.yml").write_text(yaml.safe_dump(meta))
    (root / "random_twice" / "README.md").write_text("# random_twice\n")
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "leaderboard", f"leaderboard.root={root}",
         "leaderboard.cards=[random,random_twice]", "leaderboard.settings=[gt_viewpoint]",
         "data=synthetic_tiny", "eval.db_size=all", "eval.max_queries=4", "eval.progress=false",
         "eval.n_overlays=0", f"hydra.run.dir={out}"],
        cwd=tmp_path, env={**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")},
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    run = json.loads((out / "gt_viewpoint" / "metrics.json").read_text())
    assert sorted(run["methods"]) == ["random", "random_twice"]
    twice, once = run["methods"]["random_twice"]["topx"], run["methods"]["random"]["topx"]
    assert twice["accuracy"] == once["accuracy"]
    assert run["config"]["method"]["random_twice"] == run["config"]["method"]["random"]
    again = tmp_path / "again"  # random_twice alone, random's row from the run above
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "leaderboard", f"leaderboard.root={root}",
         "leaderboard.cards=[random_twice]", "leaderboard.settings=[gt_viewpoint]",
         f"leaderboard.reuse={out}", "data=synthetic_tiny", "eval.db_size=all", "eval.max_queries=4",
         "eval.progress=false", "eval.n_overlays=0", f"hydra.run.dir={again}"],
        cwd=tmp_path, env={**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")},
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    merged = json.loads((again / "gt_viewpoint" / "metrics.json").read_text())  # reusable in turn
    assert sorted(merged["methods"]) == ["random", "random_twice"]
    assert merged["reused"]["methods"] == ["random"]
    meta["Models"][0]["Name"] = "elsewhere"
    (root / "random_twice" / "metafile.yml").write_text(yaml.safe_dump(meta))
    with pytest.raises(UserError, match=r"random_twice/metafile.yml: Models\[0\].Name must be"):
        load_cards(root)


#: small budgets for every learned part: the leaderboard tests are about rows, not accuracy
SMALL_BUDGETS = [
    "eval.db_size=all", "eval.progress=false", "eval.n_overlays=0", "trainer.enable_progress_bar=false",
    "generic_ae.max_epochs=1", "generic_ae.module.net.channels=[8,8]",
    "generic_ae.module.net.input_size=[32,32]", "ae_baseline.k=2", "ae_baseline.budget.kind=epochs",
    "ae_baseline.budget.epochs=1", "ae_baseline.init=scratch", "ae_baseline.kmeans.n_init=1",
    "ae_baseline.module.net.channels=[8,8]", "ae_baseline.module.net.input_size=[32,32]",
    "proposal_net.max_epochs=1", "place_net.max_epochs=1",
    "leaderboard.write_index=false", "leaderboard.write_cards=false",
]  # fmt: skip


def _leaderboard(args: list[str], tmp_path: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "leaderboard", *args, *SMALL_BUDGETS, f"hydra.run.dir={out}"],
        cwd=tmp_path, env={**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")},
        capture_output=True, text=True, timeout=900,
    )  # fmt: skip


def test_every_card_runs_on_a_converted_folder(real_pairs: Path, tmp_path: Path) -> None:
    """The issue-25 fixture (an A/B/label folder converted: no object boxes, no train place twice,
    one pair of another size): every card of baselines/ runs and has its row, none refused; the
    learned parts learn from the train pairs (proposal_net their change boxes, place_net their two
    images as one place)."""
    out = tmp_path / "out"
    r = _leaderboard([f"leaderboard.root={ROOT / 'baselines'}", "leaderboard.settings=[simultaneous]",
                      "data=folder", f"data.root={real_pairs}"], tmp_path, out)  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    run = json.loads((out / "simultaneous" / "metrics.json").read_text())
    assert sorted(run["methods"]) == sorted(c.name for c in load_cards(ROOT / "baselines"))
    assert "refused" not in run
    log = r.stdout + r.stderr
    assert "proposal_net: learns from the train pairs' change boxes" in log
    assert "place_net: learns from the train pairs (one place each) (10 images, 5 places)" in log


def test_a_card_that_cannot_run_gets_a_row_saying_why(tmp_path: Path) -> None:
    """The fixture without train pairs (and so without train images): random runs; lcdicd_best is
    refused before anything trains (proposal_net has no boxes to learn from), pixel_diff (its
    retrieval's generic AE has no train image) too; each refused card's row says why in both
    settings, the run exits 0 and metrics.json lists them under ``refused``. With only refused
    cards, the leaderboard exits 2 naming each reason."""
    from conftest import write_real_pairs
    from helpers import compose

    from lcdicd_zoo.commands.convert import run as run_convert

    write_real_pairs(tmp_path / "src", train_pairs=False)
    bench = tmp_path / "bench"
    run_convert(compose("convert", ["converter=pairs", f"convert.src={tmp_path / 'src'}",
                                    f"convert.dst={bench}", f"output_dir={tmp_path / 'c'}"]))  # fmt: skip
    out = tmp_path / "out"
    common = [f"leaderboard.root={ROOT / 'baselines'}", "data=folder", f"data.root={bench}"]
    r = _leaderboard([*common, "leaderboard.cards=[random,lcdicd_best,pixel_diff]"], tmp_path, out)
    assert r.returncode == 0, r.stderr[-3000:]
    for setting in ("simultaneous", "gt_viewpoint"):
        run = json.loads((out / setting / "metrics.json").read_text())
        assert list(run["methods"]) == ["random"]
        assert run["refused"]["lcdicd_best"].startswith(
            f"cannot run: {bench}: no object boxes on train images"
        )
        assert run["refused"]["pixel_diff"] == (
            f"cannot run: {bench}: the benchmark has no 'train' images to learn from (a converted folder has "
            "them where its dataset has a train split: pairs' train/ or list/train.txt)"
        )
    text = (out / "leaderboard.md").read_text()
    rows = [ln for ln in text.splitlines() if ln.startswith("| lcdicd_best ")]
    assert len(rows) == 2 and all("`conf/experiment/zoo_lcdicd_best.yaml`; cannot run: " in ln for ln in rows)
    assert "proposal_net: not trained" not in r.stdout + r.stderr  # refused before it trained
    bad = _leaderboard([*common, "leaderboard.cards=[lcdicd_best]"], tmp_path, tmp_path / "bad")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    (line,) = [ln for ln in bad.stderr.splitlines() if ln.startswith("error: ")]
    assert line.startswith(f"error: no method ran on {bench}: lcdicd_best: cannot run: ")


def test_reuse_keeps_a_refused_cards_reason() -> None:
    """A card refused in this run is refused in the merged one (even with numbers in the previous
    run); a card refused in the previous run and not rerun keeps that reason."""
    import tempfile

    from lcdicd_zoo.commands.leaderboard import merge_previous

    with tempfile.TemporaryDirectory() as tmp:
        prev = Path(tmp) / "metrics.json"
        old = _run({"a": 1, "b": 2})
        old["refused"] = {"c": "cannot run: x"}
        prev.write_text(json.dumps(old), encoding="utf-8")
        now = _run({})
        now["refused"] = {"b": "cannot run: y"}
        merged = merge_previous(now, prev, ["a", "b", "c"])
    assert merged["methods"] == {"a": {"value": 1}}
    assert merged["refused"] == {"b": "cannot run: y", "c": "cannot run: x"}


def test_cross_domain_trains_the_learned_parts_on_another_benchmark(real_pairs: Path, tmp_path: Path) -> None:
    """``train_data=<benchmark>``: on the fixture without train images, in-domain lcdicd cannot run
    (its generic AE has nothing to learn from); with ``train_data`` = the converted fixture with train
    pairs, the generic AE is trained there (its cache entry's benchmark is that one), metrics.json
    records it, the tables' titles (eval's and the leaderboard's) name it, and random, which learns
    nothing, is unaffected."""
    from conftest import write_real_pairs
    from helpers import compose

    from lcdicd_zoo.commands.convert import run as run_convert
    from lcdicd_zoo.data.content import benchmark_fingerprint
    from lcdicd_zoo.data.format_v1 import load_benchmark

    write_real_pairs(tmp_path / "src", train_pairs=False)
    bench = tmp_path / "bench"
    run_convert(compose("convert", ["converter=pairs", f"convert.src={tmp_path / 'src'}",
                                    f"convert.dst={bench}", f"output_dir={tmp_path / 'c'}"]))  # fmt: skip
    out = tmp_path / "out"
    args = [f"leaderboard.root={ROOT / 'baselines'}", "leaderboard.cards=[lcdicd,random]",
            "leaderboard.settings=[gt_viewpoint]", "data=folder", f"data.root={bench}"]  # fmt: skip
    r = _leaderboard([*args, f"train_data={real_pairs}"], tmp_path, out)
    assert r.returncode == 0, r.stderr[-3000:]
    run = json.loads((out / "gt_viewpoint" / "metrics.json").read_text())
    assert sorted(run["methods"]) == ["lcdicd", "random"] and "refused" not in run
    (folder,) = run["train_data"]["models"].values()
    assert list(run["train_data"]["models"]) == ["generic_ae"] and run["train_data"]["benchmark"] == str(
        real_pairs
    )
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    assert manifest["key"]["benchmark"] == benchmark_fingerprint(
        load_benchmark(real_pairs), tmp_path / "cache"
    )
    assert "learned parts trained on pairs-src" in (out / "leaderboard.md").read_text()
    assert "learned parts trained on pairs-src" in (out / "gt_viewpoint" / "table_b.md").read_text()
    alone = _leaderboard(args, tmp_path, tmp_path / "alone")  # in-domain: lcdicd says why
    assert alone.returncode == 0, alone.stderr[-3000:]
    refused = json.loads((tmp_path / "alone" / "gt_viewpoint" / "metrics.json").read_text())["refused"]
    assert "has no 'train' images to learn from" in refused["lcdicd"]


def _naive_front(ms: list[float], acc: list[float], ok: list[bool]) -> list[bool]:
    """The definition, pair by pair: eligible and no eligible other point no worse on both axes and
    better on one."""
    n = len(ms)
    return [
        ok[i]
        and not any(
            ok[j] and ms[j] <= ms[i] and acc[j] >= acc[i] and (ms[j] < ms[i] or acc[j] > acc[i])
            for j in range(n)
        )
        for i in range(n)
    ]


def test_pareto_front_by_hand() -> None:
    """(ms, top-X): a (10, 50), b (20, 40), c (5, 30), d (100, 60), e (10, 50), f (1, 100) an oracle,
    h (50, 60). b is beaten by a (faster and better), d by h (faster, as good); a and e are equal, so
    both stay; c is the fastest eligible, h the best; f is not eligible and beats no one."""
    ms = [10.0, 20.0, 5.0, 100.0, 10.0, 1.0, 50.0]
    acc = [50.0, 40.0, 30.0, 60.0, 50.0, 100.0, 60.0]
    ok = [True, True, True, True, True, False, True]
    want = [True, False, True, False, True, False, True]
    assert pareto_front(ms, acc, ok) == want == _naive_front(ms, acc, ok)
    assert pareto_front([3.0], [0.0]) == [True]
    gen = torch.Generator().manual_seed(0)
    for _ in range(20):  # random clouds with ties, against the definition
        m = torch.randint(1, 6, (9,), generator=gen).double().tolist()
        a = torch.randint(0, 5, (9,), generator=gen).double().tolist()
        k = (torch.rand(9, generator=gen) > 0.2).tolist()
        assert pareto_front(m, a, k) == _naive_front(m, a, k)


def test_front_of_a_run_leaves_oracles_out() -> None:
    """From a metrics dict: the oracle (by its class, or an LCD-ICD with proposal=gt) is off the front
    and does not push the others off it; the rest as the hand rule says."""

    def method(ms: float, acc: float) -> dict:
        return {"timings": {"predict_ms_per_query": ms}, "topx": {"accuracy": {"20": {"0.5": acc}}}}

    gt = {"_target_": "lcdicd_zoo.models.lcdicd.detector.LCDICDDetector",
          "proposal": {"_target_": "lcdicd_zoo.proposals.gt.GTProposals"}}  # fmt: skip
    metrics = {
        "methods": {"oracle": method(1, 100), "lcd_gt": method(2, 90), "fast": method(5, 20),
                    "slow": method(900, 40), "beaten": method(950, 30)},
        "config": {"method": {"oracle": {"_target_": "lcdicd_zoo.models.sanity.detector.OracleDetector"},
                              "lcd_gt": gt, "fast": {"_target_": "x.Fast"}}},
    }  # fmt: skip
    assert is_oracle(gt) and not is_oracle({"_target_": "x.Fast"}) and not is_oracle(None)
    assert front_of(metrics, (20, 0.5)) == {
        "oracle": False, "lcd_gt": False, "fast": True, "slow": True, "beaten": False
    }  # fmt: skip


def test_retrieval_table_by_hand() -> None:
    """Two options × two detectors: each cell is top-20 % at θ 0.5 / 0.25 of that run, LCD R@1 the
    first detector's."""

    def method(a: float, b: float, r1: float) -> dict:
        return {"topx": {"accuracy": {"20": {"0.5": a, "0.25": b}}}, "lcd": {"recall_at": {"1": r1}}}

    def run(*methods: dict) -> dict:
        return {"methods": dict(zip(["pixel_diff", "cva"], methods, strict=True)),
                "protocol": {"thresholds": [0.5, 0.25]},
                "benchmark": {"name": "w", "n_queries": 3}}  # fmt: skip

    table = retrieval_table({"ae": run(method(10, 20, 9.2), method(11, 21, 9.2)),
                             "place": run(method(40, 60, 63.8), method(30, 50, 63.8))}, 20)  # fmt: skip
    assert table.columns == ["retrieval", "LCD R@1", "pixel_diff", "cva"]
    assert table.rows == [
        ["ae", 9.2, "10.0 / 20.0", "11.0 / 21.0"],
        ["place", 63.8, "40.0 / 60.0", "30.0 / 50.0"],
    ]


def test_leaderboard_writes_the_retrieval_table(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Tiny preset, 4 queries: with two retrieval options the reference-based card pixel_diff is rerun
    with each (random, which retrieves nothing, is left out of the columns); the lcd option is the
    card's own retrieval, so its cell is the main run's pixel_diff row, and global's LCD R@1 is its run's."""
    from helpers import run_cli

    out = tmp_path / "out"
    code, text = run_cli(
        ["leaderboard", f"leaderboard.root={ROOT / 'baselines'}", "leaderboard.cards=[random,pixel_diff]",
         "leaderboard.settings=[simultaneous]", "data=synthetic_tiny", "eval.db_size=all",
         "eval.max_queries=4", "eval.progress=false", "eval.n_overlays=0", "feature=thumbnail",
         "leaderboard.write_index=false", "leaderboard.write_cards=false",
         "leaderboard.retrieval_table.options={lcd: ['retrieval=lcd'], global: ['retrieval=global']}",
         f"hydra.run.dir={out}"],
        tmp_path, monkeypatch, cache=tmp_path / "cache",
    )  # fmt: skip
    assert code == 0, text[-3000:]
    main = json.loads((out / "simultaneous" / "metrics.json").read_text())["methods"]["pixel_diff"]
    runs = {o: json.loads((out / "retrieval" / o / "metrics.json").read_text()) for o in ("lcd", "global")}
    assert all(list(r["methods"]) == ["pixel_diff"] for r in runs.values())
    assert runs["lcd"]["methods"]["pixel_diff"]["topx"] == main["topx"]
    table = (out / "retrieval_table.md").read_text()
    acc = runs["global"]["methods"]["pixel_diff"]["topx"]["accuracy"]["20"]
    r1 = runs["global"]["methods"]["pixel_diff"]["lcd"]["recall_at"]["1"]
    row = next(line for line in table.splitlines() if line.startswith("| global"))
    assert [c.strip() for c in row.strip("|").split("|")] == [
        "global",
        f"{r1:.1f}",
        f"{acc['0.5']:.1f} / {acc['0.25']:.1f}",
    ]
