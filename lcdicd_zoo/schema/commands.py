"""One schema per command (its top-level keys), and :func:`validate`, which every command runs first.

``python -m lcdicd_zoo <command>`` validates the composed config before Hydra starts the run (so a
refused config writes nothing), and each command's ``run(cfg)`` validates it again (the Python API).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from omegaconf import DictConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException

from lcdicd_zoo.detector import Setting
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.evaluation.protocol.engine import ProtocolName
from lcdicd_zoo.evaluation.protocol.topx import Mode
from lcdicd_zoo.markers import Count, Custom, Dim, Len, Limit, Max, Min, PositiveInt, Rule, Side
from lcdicd_zoo.retrieval.nbnn import Distance
from lcdicd_zoo.retrieval.ranks import RankMethod
from lcdicd_zoo.schema.common import Common, Trainer, check_data
from lcdicd_zoo.schema.components import check_component, model_keys, start
from lcdicd_zoo.schema.paths import (
    BENCHMARK_SOURCE,
    DEVICE_AVAILABLE,
    DEVICE_NAME,
    EXISTING,
    EXISTING_FOLDER,
    WRITABLE_DIR,
    required,
)
from lcdicd_zoo.schema.types import check

Data = Annotated[Any, Custom(check_data)]
Component = Annotated[Any, Custom(check_component)]


def _optional_component(node: Any, key: str) -> None:
    if node is not None:  # a union with None would hide the component's own message
        check_component(node, key)


OptionalComponent = Annotated[Any, Custom(_optional_component)]
Device = Annotated[str, DEVICE_NAME, DEVICE_AVAILABLE]
Percent = Annotated[float, Min(0, open=True), Max(100)]
Threshold = Annotated[float, Min(0, open=True), Max(1)]
MAX_SPEED_BYTES = 64 * 2**30  # speed's synthetic map features (README, "Command line": **Errors.**)


@dataclass
class FieldKeys:
    """``eval.field.*``: the change-detection field's metrics (thresholds are fractions of the LoC range)."""

    enabled: bool
    tau: Annotated[float, Min(0), Max(1)]
    box_tau: Annotated[float, Min(0), Max(1)]
    num_bins: Annotated[int, Min(2)]
    fpr_limit: Annotated[float, Min(0, open=True), Max(1)]
    iou_threshold: Annotated[float, Min(0, open=True), Max(1)]


@dataclass
class TemporalKeys:
    """``eval.temporal.*``: temporal consistency (docs/architecture.md §7.1)."""

    enabled: bool
    top_fraction: Annotated[float, Min(0, open=True), Max(1)]


@dataclass
class EvalProtocol:
    """``eval.*`` in ``conf/eval.yaml`` (README, "Evaluation")."""

    setting: Setting
    protocol: ProtocolName
    db_size: Count | Literal["all"]
    n_hypotheses: Count
    cell_px: Side
    fractions: Annotated[list[Percent], Len(1)]
    thresholds: Annotated[list[Threshold], Len(1)]
    mode: Mode
    recall_at: Annotated[list[Count], Len(1)]
    max_queries: Count | None
    pixel_metrics: bool
    field: FieldKeys
    temporal: TemporalKeys
    save_loc: bool
    n_overlays: Annotated[int, Min(0), Limit(10_000)]
    loc_memory_mb: Annotated[float, Min(0)]
    progress: bool
    device: Device
    train_missing: bool
    threads: Annotated[int, Min(0), Limit(4096)]


def unknown_method(name: str, configured: list[str]) -> ConfigError:
    """The refusal of a name in ``methods`` that has no ``method.<name>`` config (preflight's and the
    run's: ``commands.eval.build_method``)."""
    return ConfigError(
        f"methods: unknown method {name!r}; configured: {configured}. A method of your own needs its config "
        f"under method.{name} (e.g. +method@method.{name}={name})"
    )


def _methods(value: Any, key: str) -> None:
    if len(set(value)) != len(value):
        raise ConfigError(f"{key}: lists a method twice: {value}")


@dataclass
class EvalConfig(Common):
    """``conf/eval.yaml``."""

    data: Data
    trainer: Trainer
    proposal: Component
    feature: Component
    fusion: Component
    pooling: Component
    retrieval: Component  # the reference-based baselines' retrieval step (retrieval/)
    registration: Component  # aligned_diff's registration (registration/)
    index: Component  # how LCD-ICD searches the map (index/)
    method: dict
    methods: Annotated[list[str], Len(1), Custom(_methods)]
    eval: EvalProtocol
    leaderboard: dict | None = None  # conf/leaderboard.yaml (on top of eval) adds its own keys
    train_data: Annotated[str, BENCHMARK_SOURCE] | None = None  # cross-domain: the learned parts' benchmark
    reference_parts: OptionalComponent = None  # +reference_parts=...: LCD-ICD's reference-side parts

    @staticmethod
    def check_node(node: Mapping[str, Any], key: str) -> None:
        configured = sorted(node["method"])
        for name in node["methods"]:
            if name not in node["method"]:
                raise unknown_method(name, configured)
            check_component(node["method"][name], f"method.{name}")
        ae = node["method"].get("ae_baseline") or {}
        if (
            "ae_baseline" in node["methods"]
            and ae.get("selection") == "gt_reference"
            and node["eval"]["setting"] != "gt_viewpoint"
        ):
            raise ConfigError(
                "method.ae_baseline.selection=gt_reference needs the GT reference: use "
                "eval.setting=gt_viewpoint or selection=nearest_centroid / auto"
            )


@dataclass
class TrainConfig(Common):
    """``conf/train.yaml``; the trained model's config sits under its own name (``<model>.*``)."""

    OPEN = True  # the chosen model's key

    data: Data
    trainer: Trainer
    generic_ae: Component
    proposal: Component  # the boxes place_net learns from (place_net.proposal)


@dataclass
class Preview:
    n_queries: Annotated[int, Min(1), Limit(1000)]
    row_height: Side
    file_name: Annotated[str, Rule(lambda v: None if v and "/" not in v else "bad", what="a file name")]


@dataclass
class BenchmarkConfig(Common):
    """``conf/benchmark.yaml``."""

    data: Data
    preview: Preview


@dataclass
class SpeedKeys:
    dims: Annotated[list[Dim], Len(1)]
    sizes: Annotated[list[Count], Len(1)]
    parts: Annotated[int, Min(1), Limit(10_000)]
    hypotheses: Count
    width: Side
    height: Side
    repeats: Annotated[int, Min(0), Limit(100_000)]
    rank_method: RankMethod
    distance: Distance
    device: Device
    threads: Annotated[int, Min(0), Limit(4096)]
    indexes: Annotated[list[str], Len(1)]
    index_overrides: dict
    views: Annotated[int, Min(1), Limit(100_000)]
    noise: Annotated[float, Min(0)]

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        need = max(node["sizes"]) * node["parts"] * max(node["dims"]) * 4  # the float32 map features
        if need > MAX_SPEED_BYTES:
            raise ConfigError(
                f"speed.sizes: {max(node['sizes'])} images x {node['parts']} parts x {max(node['dims'])} "
                f"dims of float32 features take {need / 2**30:.0f} GiB, above the "
                f"{MAX_SPEED_BYTES // 2**30} GiB this command allows; lower speed.sizes, parts or dims"
            )


@dataclass
class SpeedConfig(Common):
    """``conf/speed.yaml``."""

    speed: SpeedKeys


def _cards(node: Any, key: str) -> None:
    """``<key>.root`` holds the cards and every name of ``<key>.cards`` is one of them."""
    from lcdicd_zoo.zoo import load_cards

    load_cards(Path(node["root"]).expanduser(), node["cards"], key=key)


@dataclass
class ZooKeys:
    root: Annotated[str, EXISTING_FOLDER]
    cards: list[str] | None
    overrides: list[str]

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        _cards(node, key)


@dataclass
class ZooConfig(Common):
    """``conf/zoo.yaml``."""

    zoo: ZooKeys


@dataclass
class ListKeys:
    group: str | None


@dataclass
class ListConfig(Common):
    """``conf/list.yaml``."""

    list: ListKeys


def _required_out(value: str) -> str | None:
    return "required: name the folder to write to, out=/path/to/folder" if value in ("", "???") else None


OutFolder = Annotated[str, Rule(_required_out), WRITABLE_DIR]


@dataclass
class ExportKeys:
    """``export.*`` in ``conf/export.yaml``."""

    train_missing: bool
    n_samples: PositiveInt
    opset: Annotated[int, Min(16), Max(20)]
    atol: Annotated[float, Min(0, open=True)]


@dataclass
class ExportConfig(Common):
    """``conf/export.yaml``; the exported model's config sits under its own name (``<model>.*``)."""

    OPEN = True  # the chosen model's key

    out: OutFolder
    data: Data
    trainer: Trainer
    generic_ae: Component
    bow_vocab: Component  # feature=bow's vocabulary (export refuses feature=bow itself)
    place_net: Component  # feature=place_net's network (conf/model/place_net.yaml)
    proposal_net: Component  # proposal=detector's network (conf/model/proposal_net.yaml)
    proposal: Component
    export: ExportKeys
    feature: Component | None = None  # feature=<name>: export that extractor instead of the model


@dataclass
class PredictKeys:
    """``predict.*``: how change boxes are cut from the LoC map."""

    tau: Annotated[float, Min(0), Max(1)]
    threshold: float | None


@dataclass
class PredictEval:
    """The ``eval.*`` keys ``predict`` reads (``conf/predict.yaml``)."""

    n_hypotheses: Count
    progress: bool
    device: Device
    train_missing: bool


@dataclass
class PredictConfig(Common):
    """``conf/predict.yaml``: one method (``method=<name>``) on a user's images."""

    query: Annotated[str, required("name an image or a folder of images, query=/path"), EXISTING]
    map: Annotated[str, required("name a folder of images or a benchmark, map=/path"), EXISTING_FOLDER]
    predict: PredictKeys
    eval: PredictEval
    trainer: Trainer
    proposal: Component
    feature: Component
    fusion: Component
    pooling: Component
    retrieval: Component
    registration: Component
    index: Component
    method: Component
    reference_parts: OptionalComponent = None
    # a zoo card's experiment (+experiment=zoo_<card>) brings its data (unused: the map is map=) and
    # its methods (the first is run: cli.predict_overrides)
    data: Any = None
    methods: list[str] | None = None


@dataclass
class ConvertKeys:
    """``convert.*`` in ``conf/convert.yaml`` (what every converter shares)."""

    src: Annotated[str, required("convert <format> SRC DST"), EXISTING_FOLDER]
    dst: Annotated[str, required("convert <format> SRC DST"), WRITABLE_DIR]
    overwrite: bool
    name: str | None
    images: Literal["copy", "link"]
    min_area_px: Count
    connectivity: Literal[4, 8]
    segmentation: Literal["rle", "none"]


@dataclass
class ConvertConfig(Common):
    """``conf/convert.yaml``; ``converter`` is built up front (schema/construct.py)."""

    convert: ConvertKeys
    converter: Component


@dataclass
class RetrievalTableKeys:
    """``leaderboard.retrieval_table.*``: retrieval options (name -> overrides) and the detector cards."""

    options: dict | None
    cards: Annotated[list[str], Len(1)] | None

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        for name, overrides in (node["options"] or {}).items():
            listed = isinstance(overrides, Sequence) and not isinstance(overrides, str)
            if not listed or not all(isinstance(o, str) for o in overrides):
                raise ConfigError(f"{key}.options.{name}: expected a list of overrides, got {overrides!r}")


@dataclass
class LeaderboardKeys:
    """``leaderboard.*`` in ``conf/leaderboard.yaml``."""

    root: Annotated[str, EXISTING_FOLDER]
    cards: Annotated[list[str], Len(1)] | None
    settings: Annotated[list[Setting], Len(1), Custom(_distinct)]
    sort_by: Annotated[list[float], Len(2, 2)]
    write_index: bool | None
    write_cards: bool | None
    reuse: Annotated[str, EXISTING_FOLDER] | None
    retrieval_table: RetrievalTableKeys

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        _cards(node, key)


def _distinct(value: Any, key: str) -> None:
    if len(set(value)) != len(value):
        raise ConfigError(f"{key}: lists a value twice: {value}")


@dataclass
class LeaderboardConfig(EvalConfig):
    """``conf/leaderboard.yaml``: eval's keys, the leaderboard's own, checked before any card runs."""

    leaderboard: LeaderboardKeys = None  # type: ignore[assignment] - required: the dataclass order

    @staticmethod
    def check_node(node: Mapping[str, Any], key: str) -> None:
        EvalConfig.check_node(node, key)
        lb, ev = node["leaderboard"], node["eval"]
        x, theta = lb["sort_by"]
        if float(x) not in [float(f) for f in ev["fractions"]]:
            raise ConfigError(f"leaderboard.sort_by: X = {x} is not one of eval.fractions {ev['fractions']}")
        if float(theta) not in [float(t) for t in ev["thresholds"]]:
            raise ConfigError(
                f"leaderboard.sort_by: theta = {theta} is not one of eval.thresholds {ev['thresholds']}"
            )
        if lb["reuse"] is not None:
            _reusable(lb)


def _reusable(lb: Mapping[str, Any]) -> None:
    """``leaderboard.reuse``: an earlier run holding each setting's metrics.json, with the rows of every
    card this run does not rerun."""
    from lcdicd_zoo.zoo import load_cards

    root, reuse = Path(lb["root"]).expanduser(), Path(lb["reuse"]).expanduser()
    every = [c.name for c in load_cards(root, key="leaderboard")]
    rerun = set(lb["cards"] or every)
    for setting in lb["settings"]:
        path = reuse / setting / "metrics.json"
        if not path.is_file():
            raise ConfigError(f"leaderboard.reuse: {path} does not exist (a leaderboard run folder holds it)")
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
            methods = set(old["methods"])
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
            raise ConfigError(
                f"leaderboard.reuse: {path} is not a run's metrics ({type(exc).__name__})"
            ) from None
        missing = [n for n in every if n not in rerun and n not in methods]
        if missing:
            raise ConfigError(f"leaderboard.reuse: {path} has no results of {missing}")


SCHEMAS: dict[str, type] = {
    "eval": EvalConfig,
    "train": TrainConfig,
    "benchmark": BenchmarkConfig,
    "speed": SpeedConfig,
    "zoo": ZooConfig,
    "list": ListConfig,
    "export": ExportConfig,
    "predict": PredictConfig,
    "convert": ConvertConfig,
    "leaderboard": LeaderboardConfig,
}


def plain(cfg: DictConfig) -> dict[str, Any]:
    """The config as plain containers, interpolations resolved (``output_dir`` left to Hydra)."""
    cfg = cfg.copy()
    with open_dict(cfg):
        cfg.pop("hydra", None)
        if "output_dir" in cfg:
            cfg.output_dir = None
    try:
        return OmegaConf.to_container(cfg, resolve=True)
    except OmegaConfBaseException as exc:
        raise ConfigError(
            f"{getattr(exc, 'full_key', '') or 'config'}: {exc.msg if hasattr(exc, 'msg') else exc}"
        ) from exc


def validate(command: str, cfg: DictConfig | Mapping[str, Any], model: str | None = None) -> None:
    """Refuse a config of ``command`` that has a wrong type, range, path or device, with one line.

    ``model``: the ``model`` group's choice (``train``, ``export``): its node ``cfg[model]`` is checked.
    """
    schema = SCHEMAS.get(command)
    if schema is None:
        return
    node = plain(cfg) if isinstance(cfg, DictConfig) else dict(cfg)
    start(node)
    models = [k for k in model_keys(node) if k not in schema.__dataclass_fields__]
    for key in models:  # the composed models (model@<name>): each checked by its own target
        check_component(node[key], key)
    check(schema, {k: v for k, v in node.items() if k not in models}, "")
    if model is not None:
        if model not in node:
            raise ConfigError(
                f"model={model}: its config is not under {model}.* (its YAML needs '# @package {model}')"
            )
        check_component(node[model], model)
        extra = sorted(set(node) - {f for f in schema.__dataclass_fields__} - {model})
        if extra:
            raise ConfigError(f"{extra[0]}: unknown key")
