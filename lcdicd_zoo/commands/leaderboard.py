"""``python -m lcdicd_zoo leaderboard``: every card's method in one eval run per setting, one leaderboard.

Each card's method is composed from the card's own experiment (``+experiment=zoo_<card>``) plus the
run's overrides and resolved there, so it is exactly the card's config; then all of them run in one
eval per setting — same benchmark, queries, per-query databases and top-X cut — under the card's
name. Writes ``<setting>/`` (every eval output), ``leaderboard.md/.csv/.json``, ``leaderboard.png``,
``pareto.png`` (top-X against ms per query, the Pareto front) and, when ``leaderboard.write_index``
allows, the index ``baselines/README.md`` and its figure; when ``leaderboard.write_cards`` allows,
every card's results (one entry per setting, from the same runs).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

from lcdicd_zoo.commands.eval import build as build_eval
from lcdicd_zoo.commands.eval import evaluate, predictor_of
from lcdicd_zoo.commands.eval import run as run_eval
from lcdicd_zoo.commands.eval import write as write_eval
from lcdicd_zoo.commands.preflight import one_line
from lcdicd_zoo.configs import config_dir
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.evaluation.reports.run_metrics import write_metrics
from lcdicd_zoo.schema import validate
from lcdicd_zoo.tables import Table
from lcdicd_zoo.zoo import Card, load_cards, update_card
from lcdicd_zoo.zoo.leaderboard import (
    leaderboard_table,
    plot_leaderboard,
    plot_pareto,
    retrieval_table,
    write_index,
)


def _key(override: str) -> str:
    """The config key an override sets (``+a.b=1`` -> ``a.b``)."""
    return override.lstrip("+~").split("=")[0]


def _own(override: str) -> bool:
    """Whether an override is the leaderboard's own (not handed to the cards' compositions)."""
    key = _key(override)
    return key in ("methods", "output_dir") or key.startswith(("leaderboard.", "hydra.", "hydra/"))


def run_overrides() -> list[str]:
    """The command line's overrides that configure the cards too (everything but the leaderboard's own)."""
    if not HydraConfig.initialized():
        return []
    return [o for o in HydraConfig.get().overrides.task if not _own(o)]


def compose_eval(overrides: list[str]) -> DictConfig:
    if GlobalHydra.instance().is_initialized():
        return compose("eval", overrides=overrides)
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        return compose("eval", overrides=overrides)


def card_methods(cards: list[Card], overrides: list[str]) -> dict[str, dict[str, Any]]:
    """Each card's method config, composed from its experiment and ``overrides`` and resolved there."""
    nodes = {}
    for card in cards:
        cfg = compose_eval([f"+experiment={card.experiment}", *overrides])
        name = card.method
        if name not in cfg.method:
            raise ConfigError(
                f"{card.folder / 'metafile.yml'}: method {name!r} is not configured by {card.experiment}"
            )
        nodes[card.name] = OmegaConf.to_container(cfg.method[name], resolve=True)
    return nodes


def eval_every_card(run_cfg: DictConfig) -> dict[str, Any]:
    """One setting's eval of every card's method in which a card that cannot run on this benchmark
    (a refusal, or a failure) does not stop the others: its reason is kept in the metrics under
    ``refused`` (:func:`lcdicd_zoo.commands.eval.evaluate`); refused only when no card ran."""
    plan = build_eval(run_cfg)
    refused: dict[str, str] = {}
    results = evaluate(plan, predictor_of(run_cfg), refused)
    if results is None:  # a non-zero rank of a distributed run: rank 0 writes
        raise ConfigError("leaderboard: runs in one process (trainer.devices=1)")
    return write_eval(run_cfg, plan, results, refused)


def add_refused_rows(
    table: Table, metrics: dict[str, Any], cards: dict[str, Card], links: bool = False
) -> Table:
    """A row per card that did not run, after the ranked ones: ``-`` in every number column and, in
    the last (config) column, the card's config and why it did not run; a cross-domain run's title
    names the benchmark the learned parts were trained on."""
    if metrics.get("train_data"):  # cross-domain: the title says where the learned parts come from
        table.title += f"; learned parts trained on {metrics['train_data']['name']}"
    for name, why in (metrics.get("refused") or {}).items():
        card = cards.get(name)
        config = f"`{card.model['Config']}`; " if card is not None else ""
        label = f"[{name}]({name}/README.md)" if links else name
        table.rows.append([label, *["-"] * (len(table.columns) - 2), f"{config}{why}"])
    return table


def _learned_models(comp: dict[str, Any]) -> list[tuple[dict[str, Any], type]]:
    """The trainable models nested in a retrieval part's config: a child node whose ``_target_``
    class says what it ``learns_from`` (place_net, the bow vocabulary, proposal_net)."""
    found = []
    for value in comp.values():
        if isinstance(value, dict) and "_target_" in value:
            cls = get_class(str(value["_target_"]))
            if getattr(cls, "learns_from", None):
                found.append((value, cls))
    return found


def _has_data(model: dict[str, Any], bench: Benchmark) -> bool:
    """Whether ``bench`` holds what ``model`` learns from (its own ``check_data``)."""
    try:
        instantiate(model).check_data(bench)
    except UserError:
        return False
    return True


def retrieval_gaps(node: dict[str, Any], bench: Benchmark | None) -> list[str] | None:
    """What a method config's retrieval step would learn from and ``bench`` lacks (``feature
    PlaceNetFeature learns from train images of ...``); empty when it can run. ``bench`` None: None
    when it has a part that learns from the benchmark (so the benchmark must be read), else empty."""
    gaps: list[str] = []
    retrieval = node.get("retrieval") or {}
    for part in ("feature", "proposal"):
        comp = retrieval.get(part) or {}
        for model, cls in _learned_models(comp):
            given = model.get("checkpoint") or comp.get("weights")  # a detector proposal's own weights file
            if not given and bench is None:
                return None
            if not given and not _has_data(model, bench):
                name = comp["_target_"].rsplit(".", 1)[-1]
                gaps.append(f"{part} {name} learns from {cls.learns_from}, which it lacks")
    return gaps


def retrieval_nodes(cfg: DictConfig, cards: list[Card], overrides: list[str]) -> dict[str, dict[str, Any]]:
    """``leaderboard.retrieval_table``: per option, the detector cards' method configs with its
    overrides; every (card, option) is composed and checked against the benchmark before any run, so a
    card that cannot use an option is refused in one line naming both and what is missing."""
    table = cfg.leaderboard.retrieval_table
    options = {str(k): [str(o) for o in v] for k, v in (table.options or {}).items()}
    if not options:
        return {}
    names = list(table.cards) if table.cards is not None else None
    chosen = [c for c in cards if names is None or c.name in names]
    missing = sorted(set(names or ()) - {c.name for c in cards})
    if missing:
        raise ConfigError(f"leaderboard.retrieval_table.cards: {missing} are not among this run's cards")
    out: dict[str, dict[str, Any]] = {}
    for option, extra in options.items():
        try:
            nodes = card_methods(chosen, [*overrides, *extra])
        except Exception as exc:  # a composition error: one line naming the option
            raise ConfigError(f"leaderboard.retrieval_table.options.{option}: {one_line(exc)}") from None
        for card, node in list(nodes.items()):
            if "retrieval" in node:
                continue
            if names is None:  # by default only the cards that retrieve references are columns
                del nodes[card]
                continue
            raise ConfigError(
                f"leaderboard.retrieval_table: card {card} cannot use option {option}: its method has no "
                "retrieval step (it does not compare the query with retrieved references)"
            )
        if not nodes:
            raise ConfigError("leaderboard.retrieval_table: none of this run's cards has a retrieval step")
        out[option] = nodes
    learned = [n for nodes in out.values() for n in nodes.values() if retrieval_gaps(n, None) is None]
    if learned:  # only then is the benchmark read: what the learned parts would learn from
        bench, _ = load_from_config(cfg.data, progress=False, on_mismatch=str(cfg.cache_on_mismatch))
        for option, nodes in out.items():
            for card, node in nodes.items():
                gaps = retrieval_gaps(node, bench)
                if gaps:
                    raise ConfigError(
                        f"leaderboard.retrieval_table: card {card} cannot use option {option} "
                        f"({' '.join(options[option])}): its {'; '.join(gaps)} ({bench.root})"
                    )
    return out


def run_retrieval_table(cfg: DictConfig, per_option: dict[str, dict[str, Any]], out: Path, x: float) -> Table:
    """One simultaneous eval per retrieval option (``<out>/retrieval/<option>/``), then the table."""
    runs = {}
    for option, nodes in per_option.items():
        run_cfg = cfg.copy()
        with open_dict(run_cfg):
            run_cfg.method = nodes
            run_cfg.methods = list(nodes)
            run_cfg.eval.setting = "simultaneous"
            run_cfg.output_dir = str(out / "retrieval" / option)
        runs[option] = run_eval(run_cfg)
    table = retrieval_table(runs, x)
    (out / "retrieval_table.md").write_text(table.to_markdown() + "\n", encoding="utf-8")
    return table


def should_write(flag: bool | None, cfg: DictConfig, cards: list[Card]) -> bool:
    """``leaderboard.write_index`` / ``write_cards``; null = the run's data is the data the cards' own
    experiment composes."""
    if flag is not None:
        return bool(flag)
    own = compose_eval([f"+experiment={cards[0].experiment}"]).data
    return OmegaConf.to_container(own, resolve=True) == OmegaConf.to_container(cfg.data, resolve=True)


def leaderboard_command(overrides: list[str]) -> str:
    """The command that reproduces the runs (overrides that change no number, e.g. ``cache_dir``, dropped)."""
    kept = [o for o in overrides if _key(o) not in ("cache_dir", "eval.progress")]
    return " ".join(["python", "-m", "lcdicd_zoo", "leaderboard", *kept])


def write_cards(cards: list[Card], runs: list[dict[str, Any]], command: str) -> None:
    """Each card's results from the leaderboard's runs (one Results entry per setting); its run time is
    its own method's (prepare + image loading + predict + protocol, summed over the settings)."""
    for card in cards:
        name = card.name  # the run's methods are keyed by card
        why = next((r["refused"][name] for r in runs if name in (r.get("refused") or {})), None)
        if why is not None:  # its results stay as they were: this benchmark gave it none
            print(f"{card.name}: not updated ({why})")
            continue
        keys = ("prepare_s", "image_load_s", "predict_s", "protocol_s")
        seconds = sum(float(r["methods"][name]["timings"].get(k, 0.0)) for r in runs for k in keys)
        update_card(card, runs, command, seconds)
        print(f"{card.name}: {card.folder / 'metafile.yml'} updated")


#: what must match for a previous run's rows to stand beside this run's (``leaderboard.reuse``)
SAME_RUN_KEYS = ("protocol", "seed")
SAME_BENCHMARK_KEYS = ("name", "n_queries", "n_objects")


def merge_previous(run: dict[str, Any], previous: Path, keep: list[str]) -> dict[str, Any]:
    """``run`` with the methods in ``keep`` that it did not run taken from ``previous`` (a metrics.json
    of an earlier leaderboard run of the same setting), which must have the same protocol, seed and
    benchmark; every method of ``keep`` must be in one of them."""
    if not previous.is_file():
        raise ConfigError(f"leaderboard.reuse: {previous} does not exist (a leaderboard run folder holds it)")
    old = json.loads(previous.read_text(encoding="utf-8"))
    for key in SAME_RUN_KEYS:
        if old.get(key) != run.get(key):
            raise ConfigError(f"leaderboard.reuse: {previous}: its {key} differs from this run's")
    for key in SAME_BENCHMARK_KEYS:
        if old["benchmark"].get(key) != run["benchmark"].get(key):
            raise ConfigError(f"leaderboard.reuse: {previous}: its benchmark {key} differs from this run's")
    now, before = run.get("refused") or {}, old.get("refused") or {}  # cards that did not run
    methods = {
        n: run["methods"][n] if n in run["methods"] else old["methods"][n]
        for n in keep
        if n in run["methods"] or (n in old["methods"] and n not in now)
    }
    refused = {n: now.get(n, before.get(n)) for n in keep if n not in methods and (n in now or n in before)}
    missing = [n for n in keep if n not in methods and n not in refused]
    if missing:
        raise ConfigError(f"leaderboard.reuse: {previous} has no results of {missing}")
    merged = {**run, "methods": methods, **({"refused": refused} if refused else {})}
    reused = [n for n in keep if n not in run["methods"] and n not in now]
    earlier = (old.get("reused") or {}).get("origin", {})  # the previous run reused rows in turn
    origin = {n: earlier.get(n, str(previous.parent)) for n in reused}
    merged["reused"] = {"from": str(previous), "methods": reused, "origin": origin}
    return merged


def run(cfg: DictConfig) -> dict[str, Any]:
    validate("leaderboard", cfg)  # every key before any work (the Python API; the CLI checked it already)
    lb = cfg.leaderboard
    root = Path(lb.root).expanduser()
    cards = load_cards(root, list(lb.cards) if lb.cards is not None else None, key="leaderboard")
    if not cards:
        raise ConfigError(f"leaderboard: no cards under {root}")
    reuse = lb.get("reuse")
    every = (
        load_cards(root, key="leaderboard") if reuse else cards
    )  # the table's rows: every card when rows are reused
    settings, sort_by = list(lb.settings), [float(v) for v in lb.sort_by]
    nodes = card_methods(cards, run_overrides())
    per_option = retrieval_nodes(cfg, cards, run_overrides())  # checked before any card runs
    out = Path(cfg.output_dir)
    runs: dict[str, dict[str, Any]] = {}
    for setting in settings:
        run_cfg = cfg.copy()
        with open_dict(run_cfg):
            run_cfg.method = nodes
            run_cfg.methods = list(nodes)
            run_cfg.eval.setting = setting
            run_cfg.output_dir = str(out / setting)
        runs[setting] = eval_every_card(run_cfg)
        if reuse:  # the other cards' rows from an earlier run on the same queries
            names = [c.name for c in every]
            runs[setting] = merge_previous(runs[setting], Path(reuse) / setting / "metrics.json", names)
            # this run's folder then holds every row, so a later leaderboard.reuse of it keeps them all
            write_metrics(runs[setting], out / setting / "metrics.json")
    by_name = {c.name: c for c in every}
    tables = [
        add_refused_rows(leaderboard_table(runs[s], by_name, sort_by), runs[s], by_name) for s in settings
    ]
    (out / "leaderboard.md").write_text("\n\n".join(t.to_markdown() for t in tables) + "\n", encoding="utf-8")
    csv = "".join(f"# {t.title}\n{t.to_csv()}" for t in tables)
    (out / "leaderboard.csv").write_text(csv, encoding="utf-8")
    summary = {"settings": settings, "sort_by": sort_by, "tables": [t.to_json() for t in tables],
               "runs": {s: str(out / s / "metrics.json") for s in settings}}  # fmt: skip
    (out / "leaderboard.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    figure = plot_leaderboard(runs, sort_by, out / "leaderboard.png")
    plot_pareto(runs, sort_by, out / "pareto.png")  # accuracy against ms per query, the front drawn
    for t in tables:
        print(t.to_markdown(), end="\n\n")
    if per_option:
        print(run_retrieval_table(cfg, per_option, out, sort_by[0]).to_markdown(), end="\n\n")
    if should_write(cfg.leaderboard.write_index, cfg, cards):
        shutil.copyfile(figure, root / "leaderboard.png")
        env = next(iter(runs.values()))["environment"]
        seconds = sum(float(r["eval_s"]) for r in runs.values())
        footer = (
            f"Command: `python -m lcdicd_zoo leaderboard` ({', '.join(settings)}: one eval run each, "
            f"every card's method on the same queries, databases and top-X cut); hardware: "
            f"{env['cpu_count']} x {env['processor'] or env['machine']}, {env['torch_threads']} threads; "
            f"{seconds:.0f} s."
        )
        if reuse:
            rerun = ", ".join(c.name for c in cards)
            footer += (
                f" Rerun with `leaderboard.cards=[{rerun}] leaderboard.reuse=<the previous run>`: "
                f"{rerun} measured in this run ({seconds:.0f} s), every other row from earlier runs on "
                "the same queries (each setting's metrics.json names the run of each row under `reused`)."
            )
        linked = [
            add_refused_rows(leaderboard_table(runs[s], by_name, sort_by, links=True), runs[s], by_name, True)
            for s in settings
        ]
        print(f"index: {write_index(root, linked, 'leaderboard.png', footer)}")
    if should_write(cfg.leaderboard.write_cards, cfg, cards):
        write_cards(cards, [runs[s] for s in settings], leaderboard_command(run_overrides()))
    print(f"leaderboard: {out / 'leaderboard.md'}")
    return {"runs": runs, "tables": [t.to_json() for t in tables]}
