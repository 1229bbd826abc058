"""``python -m lcdicd_zoo export``: a model (or a feature extractor) as ONNX files, checked against torch.

``model=<name>``: the trainable's own graphs (:class:`lcdicd_zoo.export.Exportable`), from the model
eval would use for the same data and ``<name>.*`` overrides (the cache, else trained now).
``feature=<name>``: any feature extractor, prepared as eval prepares it, as one image + boxes graph.
Every graph is run by onnxruntime on real benchmark images and compared with torch; ``manifest.json``
records the files, their inputs and outputs, the parity figures and where the weights came from.
``out=`` follows the written-output contract (docs/architecture.md §9.1): missing, empty or a previous
export (only its manifest and the files it lists), else refused before any work; written into a
temporary sibling and renamed into place.
"""

from __future__ import annotations

import json
import logging
import shutil
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from omegaconf import DictConfig

from lcdicd_zoo.commands.preflight import one_line
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.export import ExportSamples, OnnxGraph, feature_graph
from lcdicd_zoo.export.onnx_io import export_graph, require_runtime
from lcdicd_zoo.proposals import prepare_proposal, proposal_boxes
from lcdicd_zoo.schema import validate
from lcdicd_zoo.store import read_manifest
from lcdicd_zoo.store.outputs import publish, temp_folder, why_not_replaceable
from lcdicd_zoo.training import find_or_fit, run_context

log = logging.getLogger(__name__)


def pick_samples(bench: Benchmark, proposal: Any, n: int) -> ExportSamples:
    """``n`` query images evenly spread over the sorted ids (map images if there are no queries)."""
    records = sorted(bench.by_role("query") or bench.by_role("map"), key=lambda r: r.id)
    if not records:
        raise UserError(f"{bench.root}: no query or map image to check the export on")
    picks = sorted({records[int(i)].id for i in np.linspace(0, len(records) - 1, min(n, len(records)))})
    images = [bench.load_image(i) for i in picks]
    boxes = [proposal_boxes(proposal, to_tensor(im)) for im in images]  # no annotations: gt gives grid5
    return ExportSamples(picks, images, boxes)


def export_files(folder: Path) -> set[str] | None:
    """The files of a previous export in ``folder`` (its manifest and the files it lists), else None."""
    try:
        manifest = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
        if manifest.get("kind") != "onnx_export":
            return None
        return {"manifest.json", *(str(g["file"]) for g in manifest["graphs"])}
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None


def _build(node: DictConfig, key: str) -> Any:
    try:
        return instantiate(node)
    except InstantiationException as exc:
        raise ConfigError(f"{key}: cannot be built: {one_line(exc)}") from None


def run(cfg: DictConfig) -> dict[str, Any]:
    name = HydraConfig.get().runtime.choices["model"] if HydraConfig.initialized() else "generic_ae"
    validate("export", cfg, model=name)
    require_runtime()
    out = Path(cfg.out).expanduser()
    problem = why_not_replaceable(out, "export", export_files)
    if problem is not None:
        raise ConfigError(f"out: {problem}; name another folder")
    bench, _ = load_from_config(cfg.data, progress=True, on_mismatch=str(cfg.cache_on_mismatch))
    context = run_context(cfg, Path(cfg.output_dir) / "artefacts", train_missing_key="export.train_missing")
    proposal = _build(cfg.proposal, "proposal")
    prepare_proposal(proposal, bench, context)  # detector: its network from the cache, or trained now
    samples = pick_samples(bench, proposal, int(cfg.export.n_samples))
    graphs, source = _graphs(cfg, name, bench, context, samples)
    tmp = temp_folder(out)
    try:
        records = [export_graph(g, tmp, int(cfg.export.opset), float(cfg.export.atol)) for g in graphs]
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    manifest = {
        "kind": "onnx_export",
        "exported": source,
        "benchmark": {
            "root": str(bench.root),
            "content": bench.digest,
            "sample_image_ids": samples.image_ids,
        },
        "opset": int(cfg.export.opset),
        "versions": {p: _version(p) for p in ("torch", "onnx", "onnxruntime", "lcdicd_zoo")},
        "graphs": records,
    }
    (tmp / "manifest.json").write_text(json.dumps(manifest, indent=1, default=str) + "\n", encoding="utf-8")
    publish(tmp, out, None)
    for r in records:
        p = r["parity"]
        diffs = ", ".join(f"{k} {v:.2e}" for k, v in p["max_abs_diff"].items())
        n = p["samples"]
        print(f"{r['file']}: max |onnxruntime - torch| = {diffs} over {n} images (atol {p['atol']:g})")
    print(f"manifest: {out / 'manifest.json'}")
    failed = [r["file"] for r in records if not r["parity"]["passed"]]
    if failed:
        raise UserError(
            f"{failed[0]}: onnxruntime differs from torch by more than export.atol={cfg.export.atol}"
        )
    return manifest


def _graphs(
    cfg: DictConfig, name: str, bench: Benchmark, context: RunContext, samples: ExportSamples
) -> tuple[list[OnnxGraph], dict[str, Any]]:
    if cfg.get("feature") is not None:
        choice = HydraConfig.get().runtime.choices.get("feature") if HydraConfig.initialized() else None
        extractor = _build(cfg.feature, "feature")
        refusal = getattr(extractor, "export_refusal", None)  # e.g. feature=bow: OpenCV keypoints
        if refusal:
            raise UserError(refusal)
        extractor.prepare(bench, context)
        extractor.eval()
        label = choice or type(extractor).__name__
        graph = feature_graph(
            f"feature_{label}",
            extractor,
            tuple(extractor.input_size),
            samples,
            f"image: RGB uint8 (H, W, 3); boxes: (n, 4) XYXY -> features (n, {extractor.dim}) of "
            f"feature={label}: /255, each box cropped and resized to {list(extractor.input_size)} by "
            "roi_align, the extractor",
        )
        return [graph], {"feature": label, "fingerprint": extractor.fingerprint()}
    model = _build(cfg[name], name)
    if not hasattr(model, "onnx_graphs"):
        raise UserError(
            f"model={name}: {type(model).__name__} has no onnx_graphs(): it cannot be exported yet"
        )
    folder = find_or_fit(model, bench, context)
    return model.onnx_graphs(folder, samples), {
        "model": name,
        "folder": str(folder),
        "manifest": read_manifest(folder),
    }


def _version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None
