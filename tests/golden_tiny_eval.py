"""The golden tiny eval: how it is run, what of it is compared, and where its bytes are promised.

``tests/golden/tiny_eval/`` holds the **reference**: ``table_b.csv``, ``table_b.md``,
``per_object.csv`` and the ``metrics.json`` of ``python -m lcdicd_zoo eval data=synthetic_tiny
eval.db_size=all`` run on main at a66d4a8 (before the first reshaping; the AE baseline's budget and
init then: ``PAPER_AE``), less what legitimately differs between runs (timings, paths; the composed
config and group choices, whose layout the reshaping changed by design; whether the benchmark came
from the cache). The machine it was made on was not recorded (the zoo cards of that time name a 2-core
Intel Xeon).

Training and evaluation are seeded and deterministic on CPU, but the floats depend on the CPU as well
as on the packages and the thread count: torch, MKL and OpenCV pick SIMD kernels (AVX2, AVX-512, a
vendor's own path) at run time, and the summation order follows the kernel. So byte identity is a
same-machine promise. ``golden/tiny_eval/machines/*.json`` each record the same eval's outputs (file
hashes and the comparable metrics) on one machine, keyed by :func:`machine` (what decides the kernels)
and the packages and threads; a machine with a record must reproduce it byte for byte. On any machine
with the reference's package versions and torch kernels in :data:`TOLERANCE_KERNELS`, the outputs must
match the reference within :data:`ABS_TOL` / :data:`REL_TOL` (:func:`differences`), which holds across
the CPUs and thread counts measured and still catches a real change.

Record a machine: ``python tests/golden/record_machine.py [CACHE]`` (it first checks the run against
the reference within the tolerance).
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
import re
from importlib.metadata import version
from pathlib import Path
from typing import Any

import torch
from compare_eval_outputs import _strip

GOLDEN = Path(__file__).parent / "golden" / "tiny_eval"
MACHINES = GOLDEN / "machines"
EXACT = ("table_b.csv", "table_b.md", "per_object.csv")
#: the AE baseline's budget and init when the reference was made (the paper's; the defaults since
#: differ: README, "Table A")
PAPER_AE = ["ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=12", "ae_baseline.init=scratch"]
OVERRIDES = ["data=synthetic_tiny", "eval.db_size=all", "eval.progress=false", *PAPER_AE]

#: Cross-machine tolerance: a number agrees when ``|got - want| <= max(ABS_TOL, REL_TOL * |want|)``,
#: plus one unit of its last printed digit for numbers printed as text. Chosen from the deviations
#: measured in tests/test_no_behaviour_change.py's docstring (another CPU; MKL's SSE4.2 path; one
#: thread; OpenCV without its SIMD paths): no top-X value or table cell moved beyond its printed digit,
#: no metrics.json number by more than 0.5 % of itself or 0.007 absolute. A real change moves far more:
#: one object more or less found is 1/26 = 3.8 points of top-X, 20 % of a typical cell.
ABS_TOL = 0.01
REL_TOL = 0.01
#: the torch kernels (``torch.backends.cpu.get_cpu_capability()``) the tolerance was measured for. Below
#: AVX2 it does not hold: torch's scalar kernels (``ATEN_CPU_CAPABILITY=default``, as on a CPU without
#: AVX2 such as QEMU's default model) and OpenCV without its AVX / AVX2 paths each moved one object at
#: top-15 % (the test's docstring).
TOLERANCE_KERNELS = ("AVX2", "AVX512")
#: /proc/cpuinfo flags that select SIMD kernels in torch, MKL, oneDNN and OpenCV
SIMD_FLAGS = (
    "sse4_1 sse4_2 avx avx2 fma f16c avx_vnni avx512f avx512dq avx512cd avx512bw avx512vl avx512_vnni "
    "avx512_bf16 avx512_fp16 amx_tile amx_bf16 amx_int8 neon asimd sve sve2"
).split()


def _cpuinfo() -> dict[str, str]:
    """The first processor's fields of ``/proc/cpuinfo`` (empty where there is none)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {}
    fields: dict[str, str] = {}
    for line in text.split("\n\n")[0].splitlines():
        key, _, value = line.partition(":")
        fields[key.strip()] = value.strip()
    return fields


def machine() -> dict[str, Any]:
    """What decides the floats besides the packages and threads: the CPU and the kernels it selects."""
    import cv2

    info = _cpuinfo()
    flags = set((info.get("flags") or info.get("Features") or "").split())
    return {
        "arch": platform.machine(),
        "vendor": info.get("vendor_id") or info.get("CPU implementer") or platform.processor(),
        "model_name": info.get("model name") or info.get("CPU part") or "",
        "family_model": f"{info.get('cpu family', '')}/{info.get('model', '')}",
        "simd": sorted(flags.intersection(SIMD_FLAGS)),
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "opencv_cpu_features": cv2.getCPUFeaturesLine(),
    }


def tolerance_gap() -> str | None:
    """Why the tolerance was not measured for this machine's kernels, or ``None`` when it was."""
    import cv2

    kernels = torch.backends.cpu.get_cpu_capability()
    if kernels not in TOLERANCE_KERNELS:
        return f"the tolerance was measured for torch kernels {TOLERANCE_KERNELS}; here {kernels}"
    if "*AVX2" not in cv2.getCPUFeaturesLine().split():  # dispatched and available: no trailing "?"
        return f"the tolerance was measured with OpenCV's AVX2 paths; here {cv2.getCPUFeaturesLine()!r}"
    return None


def packages(names: list[str]) -> dict[str, str]:
    return {name: version(name) for name in names}


def reference() -> dict:
    """The reference ``metrics.json`` (``packages``, ``torch_threads``, ``metrics``, ...)."""
    return json.loads((GOLDEN / "metrics.json").read_text())


def reference_metrics() -> dict:
    """The reference's comparable metrics (less ``benchmark.generated``, which depends on the cache)."""
    want = reference()["metrics"]
    want["benchmark"].pop("generated", None)
    return want


def reference_differences(texts: dict[str, str], metrics: dict) -> list[str]:
    """Where a run (the texts of its :data:`EXACT` files, its :func:`comparable` metrics) differs from
    the reference beyond the tolerance."""
    problems = [
        d for n in EXACT for d in text_differences(texts[n], (GOLDEN / n).read_text(encoding="utf-8"), n)
    ]
    return problems + differences(metrics, reference_metrics(), "metrics.json")


def key_here(ref: dict) -> dict[str, Any]:
    """This machine's record key: :func:`machine`, the reference's packages as installed, threads."""
    return {
        "machine": machine(),
        "packages": packages(list(ref["packages"])),
        "torch_threads": torch.get_num_threads(),
    }


def records() -> list[tuple[Path, dict]]:
    return [(p, json.loads(p.read_text())) for p in sorted(MACHINES.glob("*.json"))]


def record_here(ref: dict) -> tuple[Path | None, dict | None]:
    """This machine's record, or ``(None, None)``."""
    key = key_here(ref)
    for path, rec in records():
        if {k: rec.get(k) for k in key} == key:
            return path, rec
    return None, None


def describe(key: dict[str, Any]) -> str:
    m = key["machine"]
    return (
        f"{m['vendor']} {m['model_name']!r} ({m['family_model']}, torch {m['torch_cpu_capability']}), "
        f"{key['torch_threads']} threads, {key['packages']}"
    )


def record_path(key: dict[str, Any]) -> Path:
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:12]
    vendor = re.sub(r"[^A-Za-z0-9]+", "_", str(key["machine"]["vendor"])) or "cpu"
    return MACHINES / f"{vendor}-{digest}.json"


def comparable(metrics: dict, run_dir: Path) -> dict:
    """``metrics.json`` less timings, run-folder paths, config, choices, environment and cache origin."""
    kept = {k: v for k, v in metrics.items() if k not in ("config", "choices", "environment")}
    kept = _strip(kept, (str(run_dir),))
    kept["benchmark"].pop("generated", None)
    return kept


def run_tiny_eval(out: Path) -> None:
    """Run the golden's eval into ``out`` (the caller sets ``LCDICD_ZOO_CACHE``)."""
    from helpers import compose

    from lcdicd_zoo.commands.eval import run as run_eval

    run_eval(compose("eval", [*OVERRIDES, f"output_dir={out}"]))


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _close(got: float, want: float, slack: float = 0.0) -> bool:
    if math.isnan(got) or math.isnan(want):
        return math.isnan(got) and math.isnan(want)
    return abs(got - want) <= max(ABS_TOL, REL_TOL * abs(want)) + slack


def _last_digit_unit(token: str) -> float:
    mantissa = token.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(token.lower().split("e")[1]) if "e" in token.lower() else 0
    return 10.0 ** (exponent - decimals)


def text_differences(got: str, want: str, where: str) -> list[str]:
    """Where two texts differ beyond the tolerance: words exactly, numbers within it (and one unit of
    their last printed digit, which rounding may flip)."""
    got_parts, want_parts = _NUMBER.split(got), _NUMBER.split(want)
    got_nums, want_nums = _NUMBER.findall(got), _NUMBER.findall(want)
    if got_parts != want_parts or len(got_nums) != len(want_nums):
        return [f"{where}: text differs beyond its numbers: {got[:80]!r} vs {want[:80]!r}"]
    return [
        f"{where}: number {i} is {g}, golden {w}"
        for i, (g, w) in enumerate(zip(got_nums, want_nums, strict=True))
        if not _close(float(g), float(w), max(_last_digit_unit(g), _last_digit_unit(w)))
    ]


def differences(got: Any, want: Any, where: str = "") -> list[str]:
    """Where ``got`` differs from ``want`` beyond the tolerance: keys, lengths, types, booleans and
    ``None`` exactly; ints and floats by :func:`_close`; strings by :func:`text_differences`."""
    if isinstance(want, dict):
        if not isinstance(got, dict):
            return [f"{where or '/'}: an object in the golden, {type(got).__name__} here"]
        if set(got) != set(want):
            return [
                f"{where or '/'}: keys differ: only here {sorted(set(got) - set(want))}, "
                f"only in the golden {sorted(set(want) - set(got))}"
            ]
        return [d for k in want for d in differences(got[k], want[k], f"{where}/{k}")]
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{where}: a list of {len(want)} in the golden, here {got!r:.60}"]
        return [
            d
            for i, (g, w) in enumerate(zip(got, want, strict=True))
            for d in differences(g, w, f"{where}[{i}]")
        ]
    if isinstance(want, bool) or want is None or isinstance(got, bool) or got is None:
        return [] if got == want and type(got) is type(want) else [f"{where}: {got!r}, golden {want!r}"]
    if isinstance(want, (int, float)):
        if not isinstance(got, (int, float)):
            return [f"{where}: {got!r}, golden {want!r}"]
        return [] if _close(float(got), float(want)) else [f"{where}: {got!r}, golden {want!r}"]
    if isinstance(want, str) and isinstance(got, str):
        return text_differences(got, want, where)
    return [] if got == want else [f"{where}: {got!r}, golden {want!r}"]
