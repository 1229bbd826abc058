"""A small table type written as Markdown, CSV and JSON (summaries, Table A / Table B), and how a
run's figures are saved beside its tables."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Table:
    """A small table: a title, column names, and rows of cells (first cell is the row label)."""

    title: str
    columns: list[str]
    rows: list[list[Any]] = field(default_factory=list)
    digits: int = 2  # decimals of floats in Markdown (CSV and JSON keep full precision)

    def to_markdown(self) -> str:
        def fmt(v: Any) -> str:
            return f"{v:.{self.digits}f}" if isinstance(v, float) else str(v)

        cells = [self.columns, *[[fmt(v) for v in r] for r in self.rows]]
        widths = [max(len(str(r[i])) for r in cells) for i in range(len(self.columns))]

        def line(row: list) -> str:
            # first column (labels) left-aligned, numbers right-aligned
            padded = (
                str(v).rjust(w) if j else str(v).ljust(w)
                for j, (v, w) in enumerate(zip(row, widths, strict=True))
            )
            return "| " + " | ".join(padded) + " |"

        out = [f"**{self.title}**", "", line(cells[0]), "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
        out += [line(r) for r in cells[1:]]
        return "\n".join(out)

    def to_json(self) -> dict[str, Any]:
        return {"title": self.title, "columns": self.columns, "rows": self.rows}

    def to_csv(self) -> str:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns)
        writer.writerows(self.rows)
        return buf.getvalue()


def save_figure(fig: Any, path: Path) -> Path:
    """Lay out a Matplotlib figure, write it to ``path`` (its folder made) at the house's 110 dpi, and
    close it (a run draws many: an open figure keeps its memory)."""
    import matplotlib.pyplot as plt  # only where a figure is saved: importing tables stays light

    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
