"""``python -m lcdicd_zoo convert <format> SRC DST``: a dataset in its native layout -> a format-v1 folder.

The converter is ``conf/converter/<format>.yaml`` (the first argument picks it); ``convert.*`` holds
what every converter shares. The folder is written next to DST under a temporary name and renamed
when it is complete and validated, so a refused layout leaves nothing behind. DST follows the
written-output contract (docs/architecture.md §9.1): it must lie apart from SRC, and an existing DST
is replaced (``convert.overwrite=true``) only when it is a previous conversion's output.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from lcdicd_zoo.data.convert import BenchmarkBuilder, Converter, ConvertError
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.data.summary import report_text
from lcdicd_zoo.schema import validate
from lcdicd_zoo.store.outputs import check_apart, publish, temp_folder, why_not_replaceable
from lcdicd_zoo.tables import Table

#: the kind of output ``convert`` writes (its marker, docs/architecture.md §9.1)
KIND = "convert"


def notes_table(notes: dict[str, int]) -> Table:
    table = Table("Conversion", ["what", "count"])
    table.rows.extend([k, v] for k, v in sorted(notes.items()))
    return table


def converter_name(cfg: DictConfig) -> str:
    """The ``converter`` option of this run (its conf/converter/ file name), else its module's name."""
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        choice = HydraConfig.get().runtime.choices.get("converter")
        if choice:
            return str(choice)
    return str(cfg.converter._target_).rsplit(".", 2)[-2]


def run(cfg: DictConfig) -> dict[str, Any]:
    validate("convert", cfg)  # every key before any work (the Python API; the CLI checked it already)
    c = cfg.convert
    src, dst = Path(str(c.src)).expanduser(), Path(str(c.dst)).expanduser()
    if not src.is_dir():
        raise ConvertError(f"{src}: source folder missing")
    check_apart(src, dst, "convert DST")
    problem = why_not_replaceable(dst, KIND)
    if problem is not None:
        raise ConvertError(f"convert DST: {problem}; name another folder")
    if dst.is_dir() and any(dst.iterdir()) and not c.overwrite:
        raise ConvertError(
            f"convert DST: {dst} holds a previous conversion (convert.overwrite=true replaces it)"
        )
    converter = instantiate(cfg.converter)
    if not isinstance(converter, Converter):
        raise ConvertError(f"converter._target_ built a {type(converter).__name__}, not a Converter")
    fmt = converter_name(cfg)
    info = {
        "name": str(c.name or f"{fmt}-{src.name}"),
        "source": {"format": fmt, "folder": str(src.resolve())},
        "converter": OmegaConf.to_container(cfg.converter, resolve=True),
    }
    tmp = temp_folder(dst)
    try:
        builder = BenchmarkBuilder(
            tmp,
            images=str(c.images),
            min_area_px=int(c.min_area_px),
            connectivity=int(c.connectivity),
            segmentation=str(c.segmentation),
        )
        converter.convert(src, builder)
        builder.finish(info)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    publish(tmp, dst, KIND)
    bench = load_benchmark(dst, check_images=False)  # validated and decoded by finish, before the rename
    notes = dict(builder.notes)
    text = report_text(bench, f"converted from {fmt} `{src}`")
    text += "\n" + notes_table(notes).to_markdown() + "\n"
    text += "".join(f"\n{line}\n" for line in builder.remarks)
    for reason, files in builder.left_out.items():
        text += f"\n**Left out: {reason}** ({len(files)})\n\n" + "".join(f"- `{f}`\n" for f in files)
    print(text)
    out_dir = Path(cfg.output_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.md").write_text(text, encoding="utf-8")
    summary = {
        "benchmark": str(dst), "format": fmt, "notes": notes, "info": bench.info,
        "remarks": builder.remarks, "left_out": builder.left_out,
    }  # fmt: skip
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    small = " eval.db_size=all" if len(bench.by_role("map")) < 100 else ""  # fewer than N = 100 map images
    print(f"benchmark: {dst}\nnext: python -m lcdicd_zoo eval data=folder data.root={dst}{small}")
    return summary
