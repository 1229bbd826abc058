"""Table A once per AE-baseline budget / init option, and the ``baselines/table_a/`` card from them.

Each option is one ``python -m lcdicd_zoo eval +experiment=paper_table_a <overrides>`` sweep (six
columns: generic k = 1, 5, 10, 15 and season-specific k = 1, 10; GT viewpoints). The card's README
holds one table per option (top-X at θ = 0.5 / 0.25 per column), the paper's NCLT row, and each
option's training seconds (what the cluster AEs' fits took, plus the start model's once) and run time;
its metafile (``Sweep: paper_table_a``) the same numbers per option.

    python benchmarks/table_a_options.py                       # every option, then the card
    python benchmarks/table_a_options.py --options steps36_shared --out /tmp/table_a
    python benchmarks/table_a_options.py --reuse --out DIR     # rebuild the card from finished sweeps
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from lcdicd_zoo.evaluation.reports.sweeps import load_jobs, table_a
from lcdicd_zoo.store.keys import cache_root
from lcdicd_zoo.training.budget import Budget

#: slug -> (label, overrides), every budget / init key explicit (defaults may change)
OPTIONS: dict[str, tuple[str, list[str]]] = {
    "epochs_scratch": (
        "epochs 12 / scratch (the paper)",
        ["ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=12", "ae_baseline.init=scratch"],
    ),
    "steps24_shared120": (
        "steps 24 / shared (shared AE: 120 steps over the map)",
        [
            "ae_baseline.budget.kind=steps",
            "ae_baseline.budget.steps=24",
            "ae_baseline.init=shared",
            "ae_baseline.shared_budget.kind=steps",
            "ae_baseline.shared_budget.steps=120",
        ],
    ),
    "steps36_scratch": (
        "steps 36 / scratch",
        ["ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=36"],
    ),
    "steps36_shared": (
        "steps 36 / shared (shared AE: 12 epochs over the map)",
        [
            "ae_baseline.budget.kind=steps",
            "ae_baseline.budget.steps=36",
            "ae_baseline.init=shared",
            "ae_baseline.shared_budget.kind=epochs",
            "ae_baseline.shared_budget.epochs=12",
        ],
    ),
    "converge36_shared": (
        "converge ≤ 36 steps (window 4, patience 2) / shared",
        [
            "ae_baseline.budget.kind=converge",
            "ae_baseline.budget.steps=36",
            "ae_baseline.budget.window=4",
            "ae_baseline.budget.patience=2",
            "ae_baseline.init=shared",
            "ae_baseline.shared_budget.kind=epochs",
            "ae_baseline.shared_budget.epochs=12",
        ],
    ),
    "steps36_generic": (
        "steps 36 / generic_ae (start: the generic AE)",
        ["ae_baseline.budget.kind=steps", "ae_baseline.budget.steps=36", "ae_baseline.init=generic_ae"],
    ),
}

#: the paper's Table A (NCLT, top-20 %), in the sweep's column order
PAPER = [28.3, 31.1, 31.6, 30.9, 29.5, 35.1]
COMMAND = "python benchmarks/table_a_options.py"


def run_sweep(overrides: list[str], sweep_dir: Path) -> float:
    cmd = [sys.executable, "-m", "lcdicd_zoo", "eval", "+experiment=paper_table_a",
           f"hydra.sweep.dir={sweep_dir}", "eval.progress=false", "eval.n_overlays=0",
           "trainer.enable_progress_bar=false", *overrides]  # fmt: skip
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - t0


def training_seconds(jobs: list[dict[str, Any]]) -> dict[str, float]:
    """Per model name, the seconds its fits took, each cache entry once (a shared or generic start
    model serves every column but was trained once; a column's own cluster AEs are its own entry)."""
    seen: dict[tuple[str, float], None] = {}
    for m in jobs:
        for key, value in m["methods"]["ae_baseline"]["timings"].items():
            if key.startswith("training_s/"):
                seen[(key.removeprefix("training_s/"), float(value))] = None
    out: dict[str, float] = {}
    for name, value in seen:
        out[name] = out.get(name, 0.0) + value
    return out


def optimiser_steps(jobs: list[dict[str, Any]], cache: Path) -> dict[str, int] | None:
    """Per model name, the optimiser steps its fits took (load-independent, unlike seconds), read from
    the cache entries whose keys match the jobs' configs; None when an entry is not found."""
    entries = []
    for path in (cache / "models" / "ae_baseline").glob("*/manifest.json"):
        entries.append(json.loads(path.read_text(encoding="utf-8")))
    steps = {"ae_baseline": 0}
    shared: set[str] = set()
    for m in jobs:
        cfg = m["config"]["ae_baseline"]
        want = {"k": cfg["k"], "variant": cfg["variant"], "init": cfg["init"],
                "budget": Budget.of(cfg["budget"], "ae_baseline.budget").key()}  # fmt: skip
        found = [e for e in entries if all(e["key"].get(k) == v for k, v in want.items())]
        if not found:
            return None
        steps["ae_baseline"] += sum(int(c["steps"]) for c in found[0]["clusters"])
        if found[0]["key"].get("shared_model"):
            shared.add(found[0]["key"]["shared_model"])
    for key in sorted(shared):
        manifest = cache / "models" / "ae_baseline_shared" / key / "manifest.json"
        if not manifest.is_file():
            return None
        data = json.loads(manifest.read_text(encoding="utf-8"))
        steps["ae_baseline_shared"] = steps.get("ae_baseline_shared", 0) + int(data["steps"])
    return steps


def option_result(slug: str, sweep_dir: Path) -> dict[str, Any]:
    jobs = load_jobs(sweep_dir)
    tables = {theta: table_a(jobs, threshold=theta) for theta in (0.5, 0.25)}
    return {
        "slug": slug,
        "label": OPTIONS[slug][0],
        "overrides": OPTIONS[slug][1],
        "columns": tables[0.5].columns[1:],
        "rows": {theta: t.rows for theta, t in tables.items()},
        "training_s": training_seconds(jobs),
        "steps": optimiser_steps(jobs, cache_root(None)),
        "run_s": sum(float(m["total_s"]) for m in jobs),
        "benchmark": jobs[0]["benchmark"],
    }


def markdown(result: dict[str, Any]) -> str:
    cols = result["columns"]
    lines = [f"| top-X | {' | '.join(cols)} |", "| --- |" + " --- |" * len(cols)]
    for (x, *a), (_, *b) in zip(result["rows"][0.5], result["rows"][0.25], strict=True):
        cells = [f"{p:.1f} / {q:.1f}" for p, q in zip(a, b, strict=True)]
        lines.append(f"| {x} | {' | '.join(cells)} |")
    lines.append(f"| paper (NCLT), 20% | {' | '.join(f'{v:.1f}' for v in PAPER)} |")
    return "\n".join(lines)


def write_card(results: list[dict[str, Any]], folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    bench = results[0]["benchmark"]
    parts = [
        "# Table A: the AE baseline's k and variant, per training budget and initialisation\n",
        "The paper's Table A (top-X accuracy of the AE baseline with GT viewpoints: each query is served "
        "by its GT reference's cluster AE) at the default size, once per `ae_baseline.budget` / "
        "`ae_baseline.init` option. Cells: θ = 0.5 / θ = 0.25 coverage; the last row is the paper's "
        "NCLT top-20 % (one threshold). Written by `" + COMMAND + "`; each option is one "
        "`python -m lcdicd_zoo eval +experiment=paper_table_a <overrides>` sweep.\n",
        f"Benchmark: {bench['name']} ({bench['n_queries']} queries, {bench['n_objects']} objects).\n",
        "The shipped default is `steps 24 / shared` (120-step shared AE), chosen on another world "
        "(`data.generator.seed=1`) within the main job's 5 minutes; the README's Table A section "
        "gives the selection. Training seconds are each fit's as its cache entry recorded it when it "
        "was trained, on a 2-core CPU often shared with other jobs; the optimiser steps do not depend "
        "on the load.\n",
        "<!-- results:start (written by python benchmarks/table_a_options.py) -->\n",
    ]
    for r in results:
        train = ", ".join(f"{k} {v:.0f} s" for k, v in sorted(r["training_s"].items()))
        if r["steps"]:
            train += " (" + ", ".join(f"{k} {v} optimiser steps" for k, v in sorted(r["steps"].items())) + ")"
        parts.append(f"## {r['label']}\n")
        parts.append(f"Overrides: `{' '.join(r['overrides']) or '(none: the defaults)'}`\n")
        parts.append(markdown(r) + "\n")
        parts.append(
            f"Training: {train}; the six jobs ran {r['run_s']:.0f} s (a model already in the cache "
            "is not trained again).\n"
        )
    parts.append("<!-- results:end -->\n")
    (folder / "README.md").write_text("\n".join(parts), encoding="utf-8")
    models = []
    for r in results:
        metrics = {}
        for theta in (0.5, 0.25):
            for x, *vals in r["rows"][theta]:
                for col, v in zip(r["columns"], vals, strict=True):
                    metrics[f"{col}, top-{x} cov>={100 * theta:g}%"] = round(float(v), 4)
        models.append({
            "Name": f"table_a_{r['slug']}",
            "In Collection": "table_a",
            "Config": "conf/experiment/paper_table_a.yaml",
            "Metadata": {
                "Overrides": " ".join(r["overrides"]),
                "Training time (s)": {k: round(v, 1) for k, v in sorted(r["training_s"].items())},
                "Optimiser steps": r["steps"],
                "Run time (s)": round(r["run_s"], 1),
                "Command": COMMAND,
            },
            "Results": [{
                "Task": "Image Change Detection",
                "Dataset": f"{bench['name']} ({bench['n_queries']} queries, {bench['n_objects']} objects)",
                "Protocol": {"setting": "gt_viewpoint", "selection": "gt_reference"},
                "Metrics": metrics,
            }],
        })  # fmt: skip
    meta = {
        "Sweep": "paper_table_a",
        "Collections": [{"Name": "table_a", "README": "baselines/table_a/README.md"}],
        "Models": models,
    }
    (folder / "metafile.yml").write_text(yaml.safe_dump(meta, sort_keys=False, allow_unicode=True), "utf-8")


def main() -> None:
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=fmt)
    parser.add_argument("--options", nargs="+", default=list(OPTIONS), choices=list(OPTIONS))
    parser.add_argument("--out", type=Path, default=Path("table_a_sweeps"), help="a sweep folder per option")
    parser.add_argument("--reuse", action="store_true", help="use a finished sweep instead of rerunning")
    parser.add_argument("--card", default="baselines/table_a", help="card folder ('': none)")
    args = parser.parse_args()
    results = []
    for slug in args.options:
        sweep_dir = args.out / slug
        if not (args.reuse and (sweep_dir / "table_a.csv").exists()):
            print(f"== {slug}: {run_sweep(OPTIONS[slug][1], sweep_dir):.0f} s", flush=True)
        results.append(option_result(slug, sweep_dir))
        print(f"\n### {results[-1]['label']}\n\n{markdown(results[-1])}\n", flush=True)
        r = results[-1]
        print(json.dumps({"training_s": r["training_s"], "steps": r["steps"], "run_s": r["run_s"]}))
    if args.card:  # a Path("") would be "." and write over the checkout's README
        write_card(results, Path(args.card))
        print(f"card: {args.card}")


if __name__ == "__main__":
    main()
