"""The reshapings changed no result: the tiny eval reproduces the golden one (tests/golden_tiny_eval.py).

Two promises, one eval run from an empty cache:

- on a machine with a record in ``tests/golden/tiny_eval/machines/`` (same CPU kernels, packages and
  threads), byte for byte: the three tables' files and every comparable ``metrics.json`` value;
- on any machine with the reference's package versions and AVX2 kernels in torch and OpenCV, within the
  stated tolerance of the reference (``ABS_TOL`` / ``REL_TOL`` in tests/golden_tiny_eval.py).
  Elsewhere each test skips and says why.

Deviations measured from the reference (its own machine was not recorded; the zoo cards of its time
name a 2-core Intel Xeon, where its runs were byte-identical), each from an empty cache with
``python tests/golden/record_machine.py --check`` on an AMD EPYC (family 23 model 49, AVX2, 2 threads),
the environment variable before it:

| run | the 3 files | numbers that differ | largest |
| --- | --- | --- | --- |
| as is | identical | 40 | 0.0069 (a %), 0.0020 (a fraction) |
| ``MKL_ENABLE_INSTRUCTIONS=SSE4_2 MKL_CBWR=COMPATIBLE`` | identical | 46 | 1 of 331; 0.056 of 11.31 % |
| ``OMP_NUM_THREADS=1 MKL_NUM_THREADS=1`` | identical | 40 | as "as is" (the same numbers) |
| ``OPENCV_CPU_DISABLE=AVX,AVX2,FMA3,POPCNT`` | top-15 %: one object | 54 | 3.85 (1 of 26 objects) |
| ``ATEN_CPU_CAPABILITY=default`` (scalar kernels) | top-15 %: one object | 68 | 3.85 (1 of 26 objects) |

The last two are beyond the tolerance, so the tolerance test skips without AVX2 kernels.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from golden_tiny_eval import (
    EXACT,
    comparable,
    describe,
    differences,
    key_here,
    packages,
    record_here,
    records,
    reference,
    reference_differences,
    reference_metrics,
    run_tiny_eval,
    sha256,
    text_differences,
    tolerance_gap,
)


@pytest.fixture(scope="module")
def tiny_eval(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One run of the golden's eval from an empty cache, shared by both promises."""
    ref = reference()
    here = packages(list(ref["packages"]))
    if here != ref["packages"]:
        pytest.skip(f"the golden was made with {ref['packages']}; here {here}: neither promise applies")
    tmp = tmp_path_factory.mktemp("golden")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("LCDICD_ZOO_CACHE", str(tmp / "cache"))
        run_tiny_eval(tmp / "run")
    return tmp / "run"


@pytest.mark.slow
def test_tiny_eval_is_byte_identical_on_a_recorded_machine(request: pytest.FixtureRequest) -> None:
    path, rec = record_here(reference())
    if rec is None:
        known = "; ".join(describe(r) for _, r in records()) or "none"
        pytest.skip(
            f"byte identity is promised per machine and none is recorded for this one "
            f"({describe(key_here(reference()))}); recorded: {known}. "
            f"Record it with python tests/golden/record_machine.py"
        )
    tiny_eval: Path = request.getfixturevalue("tiny_eval")  # after the skip: no eval for nothing
    for name in EXACT:
        assert sha256(tiny_eval / name) == rec["files"][name], f"{name} differs from {path.name}"
    assert comparable(json.loads((tiny_eval / "metrics.json").read_text()), tiny_eval) == rec["metrics"]


@pytest.mark.slow
def test_tiny_eval_matches_the_reference_within_tolerance_on_any_machine(
    request: pytest.FixtureRequest,
) -> None:
    if gap := tolerance_gap():
        pytest.skip(gap)
    tiny_eval: Path = request.getfixturevalue("tiny_eval")
    texts = {name: (tiny_eval / name).read_text(encoding="utf-8") for name in EXACT}
    got = comparable(json.loads((tiny_eval / "metrics.json").read_text()), tiny_eval)
    problems = reference_differences(texts, got)
    assert not problems, f"{len(problems)} differences beyond the tolerance, e.g.\n" + "\n".join(
        problems[:20]
    )


def test_the_tolerance_passes_float_noise_and_catches_real_changes() -> None:
    """Hand-worked: ABS_TOL = 0.01, REL_TOL = 0.01.

    - 11.3096 vs 11.3027 (0.0069 apart, the largest cross-CPU deviation seen) agrees;
    - 26.923 vs 30.769 (one object of 26 more found) does not; nor 0.50 vs 0.52 (0.02 > 0.01);
    - 11.257 vs 11.313 (0.056 <= 0.01 * 11.313 = 0.113) agrees; 330 vs 331 (1 <= 3.31) agrees;
    - 2000.0 vs 2019.0 (19 <= 20.19) agrees; 2000.0 vs 2021.0 does not;
    - printed "0.113" vs "0.114" agrees (one unit of the last digit), "7.7" vs "7.9" does not;
    - a renamed key, a longer list, True vs False, 1 vs True and a changed word all fail.
    """
    assert differences({"a": [11.3096, 11.257, 330, 2000.0]}, {"a": [11.3027, 11.313, 331, 2019.0]}) == []
    assert differences(26.923, 30.769) and differences(0.50, 0.52) and differences(2000.0, 2021.0)
    assert text_differences("0.113", "0.114", "t") == []
    assert text_differences("| lcdicd | 7.7 |", "| lcdicd | 7.9 |", "t")
    assert text_differences("lcdicd,7.7", "ae,7.7", "t")
    assert differences({"b": 1}, {"a": 1}) and differences([1, 2, 3], [1, 2])
    assert differences(True, False) and differences(1, True) and differences(None, 0.0)


def test_a_recorded_machine_names_its_key_and_matches_the_reference_shape() -> None:
    """Every record holds the key fields and the reference's metrics keys (no stale record)."""
    ref = reference()
    for path, rec in records():
        assert set(rec) >= {"machine", "packages", "torch_threads", "files", "metrics"}, path.name
        assert set(rec["files"]) == set(EXACT), path.name
        assert rec["packages"].keys() == ref["packages"].keys(), path.name
        assert isinstance(rec["torch_threads"], int), path.name
        assert differences(rec["metrics"], reference_metrics(), path.name) == [], path.name


def test_another_machine_finds_no_record_and_scalar_kernels_get_no_tolerance(monkeypatch) -> None:
    """A CPU whose kernels differ (here: AVX-512 in place of this machine's) has no record, so the byte
    test skips there; torch's scalar kernels have no measured tolerance, so that test skips too."""
    import golden_tiny_eval

    here = golden_tiny_eval.machine()
    other = {**here, "torch_cpu_capability": "AVX512" if here["torch_cpu_capability"] != "AVX512" else "AVX2"}
    monkeypatch.setattr(golden_tiny_eval, "machine", lambda: other)
    assert golden_tiny_eval.record_here(reference()) == (None, None)
    monkeypatch.setattr(golden_tiny_eval.torch.backends.cpu, "get_cpu_capability", lambda: "DEFAULT")
    assert "DEFAULT" in (tolerance_gap() or "")
