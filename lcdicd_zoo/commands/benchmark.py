"""``python -m lcdicd_zoo benchmark``: obtain, validate and summarise a benchmark; write a preview sheet."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from lcdicd_zoo.data.preview import write_preview
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.data.summary import report_text, summarize
from lcdicd_zoo.schema import validate

log = logging.getLogger(__name__)


def run(cfg: DictConfig) -> dict:
    validate("benchmark", cfg)
    out_dir = Path(cfg.output_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bench, report = load_from_config(cfg.data, progress=True, on_mismatch=str(cfg.cache_on_mismatch))
    how = (
        f"generated in {report.seconds:.1f} s"
        if report.generated
        else f"loaded and validated in {report.seconds:.1f} s"
    )
    tables = summarize(bench)
    extra = [f"- exported as format v1 to `{report.exported_to}`"] if report.exported_to else []
    text = report_text(bench, how, extra)
    print(text)
    preview = (
        write_preview(
            bench,
            out_dir / cfg.preview.file_name,
            n_queries=cfg.preview.n_queries,
            row_height=cfg.preview.row_height,
        )
        if bench.by_role("query")
        else "none written (the benchmark has no query images)"
    )
    (out_dir / "summary.md").write_text(text, encoding="utf-8")
    summary = {
        "benchmark": bench.info.get("name"),
        "root": str(bench.root),
        "generated": report.generated,
        "seconds": report.seconds,
        "exported_to": str(report.exported_to) if report.exported_to else None,
        "tables": [t.to_json() for t in tables],
        "config": OmegaConf.to_container(cfg.data, resolve=True),
    }
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    print(f"preview sheet: {preview}\nsummary: {out_dir / 'summary.md'}")
    return summary
