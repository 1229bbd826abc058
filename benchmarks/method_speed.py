"""Milliseconds per query of every zoo card's method, stage by stage, and its ratio to lcdicd_best.

Run from a checkout, with the package installed (a few minutes on the default benchmark)::

    python benchmarks/method_speed.py [--queries 40] [--cards pixel_diff,ssim_diff] [--threads 2] \
        [hydra overrides ...]

Each card's method is composed from its own experiment (``+experiment=zoo_<card>``) plus the
overrides, exactly as ``python -m lcdicd_zoo leaderboard`` composes it; then all of them are evaluated
in one eval run in the simultaneous setting on the same seeded subset of queries (``eval.max_queries``,
the protocol's seeded choice) and databases. Only prediction is timed: a stage is what the detector
reports in ``Prediction.timings`` (``retrieval`` / ``load_reference`` / ``register`` / ``compare`` for
the reference-based ones, ``features`` / ``lcd`` / ``icd`` for LCD-ICD, ...), summed over the queries
and divided by their count, as ``metrics.json``'s ``stage_ms_per_query/*``; ``total`` is the whole
predict call per query (``predict_ms_per_query``), so it includes what no stage names. Models and
map features come from the cache (trained first when missing: that is ``prepare``, not timed here).
The field metrics and pixel metrics are switched off (they are protocol, not prediction).
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import torch
from omegaconf import open_dict

from lcdicd_zoo.commands.eval import build, evaluate
from lcdicd_zoo.commands.leaderboard import card_methods, compose_eval
from lcdicd_zoo.tables import Table
from lcdicd_zoo.zoo import load_cards

#: the cards that compare the query with retrieved references (issue 22's ≤ 100 ms target), and the yardstick
REFERENCE_CARDS = (
    "pixel_diff",
    "ssim_diff",
    "cva",
    "aligned_diff",
    "pca_kmeans",
    "feature_diff",
    "patch_knn",
    "ae_baseline",
)
YARDSTICK = "lcdicd_best"
STAGE_PREFIX = "stage_ms_per_query/"


def stage_table(timings: dict[str, dict[str, float]], yardstick: str | None, title: str) -> Table:
    """One row per card: ms per query of each stage any card reports, the total, total / yardstick's."""
    stages = sorted(
        {k[len(STAGE_PREFIX) :] for t in timings.values() for k in t if k.startswith(STAGE_PREFIX)}
    )
    base = timings.get(yardstick, {}).get("predict_ms_per_query") if yardstick else None
    table = Table(title, ["card", *stages, "total ms/query", f"x {yardstick or YARDSTICK}"], digits=1)
    for card, t in timings.items():
        total = float(t["predict_ms_per_query"])
        table.rows.append(
            [
                card,
                *[float(t[STAGE_PREFIX + s]) if STAGE_PREFIX + s in t else "-" for s in stages],
                total,
                f"{total / base:.1f}" if base else "-",
            ]
        )
    return table


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=40, help="seeded subset of queries (eval.max_queries)")
    parser.add_argument("--cards", default=",".join((*REFERENCE_CARDS, YARDSTICK)), help="comma-separated")
    parser.add_argument("--root", default="baselines", help="the cards' folder")
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's)")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides for every card")
    args = parser.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    cards = load_cards(Path(args.root), [c for c in args.cards.split(",") if c], key="leaderboard")
    overrides = ["eval.progress=false", *args.overrides]  # no progress bars in the printed table
    nodes = card_methods(cards, overrides)
    with tempfile.TemporaryDirectory(prefix="method_speed-") as tmp:
        cfg = compose_eval(overrides)
        with open_dict(cfg):
            cfg.method = nodes
            cfg.methods = list(nodes)
            cfg.eval.setting = "simultaneous"
            cfg.eval.max_queries = args.queries
            cfg.eval.pixel_metrics = False
            cfg.eval.field.enabled = False
            cfg.eval.progress = False
            cfg.output_dir = tmp
        plan = build(cfg)
        results = evaluate(plan) or []
    timings = {r.name: r.timings for r in results}
    env = f"{os.cpu_count()} CPUs, torch {torch.__version__}, {torch.get_num_threads()} threads"
    title = (
        f"ms per query by stage, simultaneous setting, {len(plan.queries)} seeded queries of "
        f"{plan.bench.info.get('name', plan.bench.root)} (N = {plan.settings.db_size}, "
        f"Y = {plan.settings.n_hypotheses}); {env}"
    )
    print(stage_table(timings, YARDSTICK if YARDSTICK in timings else None, title).to_markdown())
    for r in results:
        if r.topx is not None:
            acc = r.topx.accuracy
            print(f"{r.name}: top-20% θ=0.5 {acc[20.0][0.5]:.1f} (on these {len(plan.queries)} queries)")


if __name__ == "__main__":
    main()
