"""The paper's Table A layout from a sweep's jobs: rows top-X, columns k per variant."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback

from lcdicd_zoo.tables import Table

log = logging.getLogger(__name__)

VARIANT_LABEL = {"generic": "generic", "season_specific": "season-specific"}


def table_a(job_metrics: list[dict[str, Any]], threshold: float = 0.5, method: str = "ae_baseline") -> Table:
    """Columns ordered generic before season-specific, then by k; one column per job."""
    cols = []
    for m in job_metrics:
        ae = m["config"]["ae_baseline"]
        cols.append((0 if ae["variant"] == "generic" else 1, int(ae["k"]), ae["variant"], m))
    cols.sort(key=lambda c: (c[0], c[1]))
    first = cols[0][3]["methods"][method]["topx"]
    fractions = first["fractions"]
    crit = "coverage" if first["mode"] == "coverage" else "IoU"
    table = Table(
        f"Top-X accuracy [%] of the AE baseline ({crit} >= {100 * threshold:g}%, "
        f"{cols[0][3]['protocol']['setting']}), {cols[0][3]['benchmark']['name']}",
        ["top-X", *[f"{VARIANT_LABEL[v]}, k={k}" for _, k, v, _ in cols]],
        digits=1,
    )
    key = f"{threshold:g}"
    for x in fractions:
        xs = f"{x:g}"
        table.rows.append(
            [f"{xs}%", *[float(c[3]["methods"][method]["topx"]["accuracy"][xs][key]) for c in cols]]
        )
    return table


def write_table_a(sweep_dir: Path) -> list[Path]:
    """Read every ``*/metrics.json`` under ``sweep_dir``; write ``table_a[_<θ>].md/.csv`` there."""
    metrics = [json.loads(p.read_text(encoding="utf-8")) for p in sorted(sweep_dir.glob("*/metrics.json"))]
    if not metrics:
        raise FileNotFoundError(f"{sweep_dir}: no job metrics.json to build Table A from")
    written = []
    thresholds = metrics[0]["protocol"]["thresholds"]
    for i, theta in enumerate(thresholds):
        t = table_a(metrics, threshold=float(theta))
        stem = "table_a" if i == 0 else f"table_a_{100 * float(theta):g}"
        for suffix, text in ((".md", t.to_markdown() + "\n"), (".csv", t.to_csv())):
            path = sweep_dir / f"{stem}{suffix}"
            path.write_text(text, encoding="utf-8")
            written.append(path)
        print(t.to_markdown())
    return written


class TableACallback(Callback):
    """At the end of a multirun, aggregate its jobs into Table A."""

    def on_multirun_end(self, config, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        for path in write_table_a(sweep_dir):
            log.info("Table A: %s", path)
