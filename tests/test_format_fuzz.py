"""Property-based tests of the format-v1 reader: random edits of a valid annotations.json never crash it.

Whatever the edit (a key deleted, a value replaced by any JSON value, a record duplicated, bytes of the
file changed), the reader either accepts the result or raises its own FormatError, which names the
file; never another exception (hypothesis shrinks any counterexample to a minimal edit).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from conftest import add_train_pairs, write_small_benchmark
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lcdicd_zoo.data.format_v1 import FormatError, load_benchmark, parse_benchmark

SETTINGS = settings(
    max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.sampled_from([10**400, -(10**400), 2**31, 2**63, 0, -1])
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=8,
)


@pytest.fixture(scope="module", params=["1", "1.3"])
def valid(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """The small benchmark as version 1, and as 1.3 with its train pairs (their records fuzzed too)."""
    root = tmp_path_factory.mktemp("fuzz") / "small"
    data = write_small_benchmark(root)
    return root, add_train_pairs(root, data) if request.param == "1.3" else data


def _paths(data: object, prefix: tuple = ()) -> list[tuple]:
    """Every (container path, key) of the JSON tree."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append((*prefix, k))
            out += _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.append((*prefix, i))
            out += _paths(v, (*prefix, i))
    return out


def _edit(data: dict, path: tuple, kind: str, value: object) -> dict:
    data = copy.deepcopy(data)
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    last = path[-1]
    if kind == "delete":
        del parent[last]
    elif kind == "replace":
        parent[last] = value
    elif kind == "duplicate" and isinstance(parent, list):
        parent.insert(last, copy.deepcopy(parent[last]))
    elif kind == "add" and isinstance(parent[last], dict):
        parent[last]["extra"] = value
    return data


def _read(data: object, root: Path) -> None:
    try:
        parse_benchmark(data, root, root / "annotations.json")
    except FormatError as exc:
        assert "annotations.json" in str(exc)


@SETTINGS
@given(st.data())
def test_random_edits_raise_only_format_errors(valid, data) -> None:
    root, doc = valid
    edits = data.draw(st.integers(1, 3))
    for _ in range(edits):
        paths = _paths(doc)
        if not paths:
            break
        path = data.draw(st.sampled_from(paths))
        kind = data.draw(st.sampled_from(["delete", "replace", "duplicate", "add"]))
        doc = _edit(doc, path, kind, data.draw(json_values))
    _read(doc, root)


@SETTINGS
@given(st.sampled_from(["info", "images", "categories", "annotations", "pairs"]), json_values)
def test_any_value_in_place_of_a_section(valid, section, value) -> None:
    root, doc = valid
    _read({**doc, section: value}, root)


@SETTINGS
@given(st.data())
def test_changed_bytes_of_the_file(valid, tmp_path_factory, data) -> None:
    """Byte-level damage of annotations.json (through the file reader: JSON syntax, UTF-8, nesting)."""
    root, doc = valid
    raw = bytearray(json.dumps(doc).encode())
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(raw) - 1))
        op = data.draw(st.sampled_from(["set", "delete", "insert"]))
        b = data.draw(st.integers(0, 255))
        if op == "set":
            raw[i] = b
        elif op == "delete":
            del raw[i]
        else:
            raw.insert(i, b)
    bad = tmp_path_factory.mktemp("bytes")
    for name in {im["file_name"] for im in doc["images"]}:
        (bad / name).parent.mkdir(parents=True, exist_ok=True)
        (bad / name).write_bytes((root / name).read_bytes())
    (bad / "annotations.json").write_bytes(bytes(raw))
    try:
        load_benchmark(bad)
    except FormatError as exc:
        assert "annotations.json" in str(exc) or str(bad) in str(exc)
