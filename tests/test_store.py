"""The cache's building blocks (lcdicd_zoo.store): hashes, manifests, verification, one builder, temps."""

from __future__ import annotations

import json
import logging
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lcdicd_zoo.errors import CacheError
from lcdicd_zoo.store import StatIndex, clean_stale, key_lock, obtain, verify_entry, write_manifest
from lcdicd_zoo.store import digest as digest_module

SHA_ABC = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"  # FIPS 180-2, sha256("abc")


def test_sha256_and_the_stat_index(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The index hashes a file once and then trusts its (size, mtime, ctime); a file changed within the
    racy window is never remembered, so an immediate same-size rewrite ("abc" -> "abd") is seen."""
    (tmp_path / "f").write_bytes(b"abc")
    assert digest_module.sha256_file(tmp_path / "f") == SHA_ABC
    calls = []
    real = digest_module.sha256_file
    monkeypatch.setattr(digest_module, "sha256_file", lambda p: calls.append(p) or real(p))
    racy = StatIndex(None)  # default window: the file was written just now
    assert racy.digest(tmp_path, "f") == SHA_ABC and racy.digest(tmp_path, "f") == SHA_ABC
    assert len(calls) == 2  # not remembered
    (tmp_path / "f").write_bytes(b"abd")
    assert racy.digest(tmp_path, "f") == digest_module.sha256_bytes(b"abd")
    (tmp_path / "f").write_bytes(b"abc")
    index = StatIndex(tmp_path / "index.json", racy_s=0.0)
    calls.clear()
    assert index.digest(tmp_path, "f") == SHA_ABC and index.digest(tmp_path, "f") == SHA_ABC
    assert len(calls) == 1  # hashed once, then from the index
    index.save()
    reloaded = StatIndex(tmp_path / "index.json", racy_s=0.0)
    assert reloaded.digest(tmp_path, "f") == SHA_ABC and len(calls) == 1  # persisted
    time.sleep(0.05)  # past the file system's timestamp tick
    (tmp_path / "f").write_bytes(b"xyz")
    assert reloaded.digest(tmp_path, "f") == digest_module.sha256_bytes(b"xyz") and len(calls) == 2
    (tmp_path / "index.json").write_text("{not json")
    assert StatIndex(tmp_path / "index.json").digest(tmp_path, "f") == digest_module.sha256_bytes(b"xyz")


def _entry(folder: Path) -> Path:
    (folder / "sub").mkdir(parents=True)
    (folder / "a.bin").write_bytes(b"abc")
    (folder / "sub" / "b.bin").write_bytes(b"")
    write_manifest(folder, {"key": {"x": 1}})
    return folder


def test_manifest_records_every_file_and_verification_names_what_is_wrong(tmp_path: Path) -> None:
    e = _entry(tmp_path / "e")
    manifest = json.loads((e / "manifest.json").read_text())
    assert manifest["files"] == {
        "a.bin": {"size": 3, "sha256": SHA_ABC},
        "sub/b.bin": {"size": 0, "sha256": digest_module.sha256_bytes(b"")},
    }
    assert manifest["key"] == {"x": 1} and manifest["cache_format"] == 1
    assert verify_entry(e, {"key": {"x": 1}}).ok
    assert verify_entry(tmp_path / "none").state == "missing"
    cases = [
        (lambda: (e / "a.bin").write_bytes(b"abd"), "a.bin: content differs from the manifest (sha256)"),
        (lambda: (e / "a.bin").write_bytes(b"ab"), "a.bin: 2 bytes, the manifest records 3"),
        (lambda: (e / "a.bin").unlink(), "a.bin: file missing"),
        (
            lambda: (e / "manifest.json").write_text("{bad"),
            "manifest.json is not valid JSON (JSONDecodeError)",
        ),
        (lambda: (e / "manifest.json").write_text("[1]"), "manifest.json is not a JSON object"),
        (lambda: (e / "manifest.json").unlink(), "no manifest.json (an unfinished or foreign folder)"),
    ]
    for damage, reason in cases:
        e = _entry(tmp_path / f"e{len(reason)}-{reason[:3]}")
        damage()
        verdict = verify_entry(e, {"key": {"x": 1}})
        assert verdict.state == "damaged" and verdict.reason == reason
    other = verify_entry(_entry(tmp_path / "other"), {"key": {"x": 2}})
    assert other.reason == "manifest.json: 'key' differs from this run's (other inputs)"


def _builder(calls: list[Path]):
    def build(tmp: Path) -> dict:
        calls.append(tmp)
        (tmp / "data.txt").write_text(f"build {len(calls)}")
        return {"kind": "test"}

    return build


def test_obtain_builds_once_rebuilds_damage_or_refuses_it(tmp_path: Path, caplog) -> None:
    entry, calls = tmp_path / "area" / "k1", []
    assert obtain(entry, _builder(calls), expected={"key": 1}) == entry
    assert obtain(entry, _builder(calls), expected={"key": 1}) == entry
    assert len(calls) == 1 and (entry / "data.txt").read_text() == "build 1"
    assert sorted(p.name for p in entry.parent.iterdir()) == [".locks", "k1"]  # no temporary left
    (entry / "data.txt").write_text("build X")  # same size, other bytes
    with pytest.raises(
        CacheError, match=r"k1 is damaged \(data.txt: content differs .*cache_on_mismatch=refuse"
    ):
        obtain(entry, _builder(calls), expected={"key": 1}, on_mismatch="refuse")
    assert (entry / "data.txt").read_text() == "build X" and len(calls) == 1  # refused: left as it is
    with caplog.at_level(logging.WARNING, logger="lcdicd_zoo.store.publish"):
        assert obtain(entry, _builder(calls), expected={"key": 1}) == entry
    assert len(calls) == 2 and (entry / "data.txt").read_text() == "build 2"
    reason = "data.txt: content differs from the manifest (sha256)"
    assert [r.getMessage() for r in caplog.records] == [
        f"cache entry {entry} is damaged ({reason}); rebuilding the entry"
    ]
    assert sorted(p.name for p in entry.parent.iterdir()) == [".locks", "k1"]  # the damaged copy is gone
    assert obtain(entry, _builder(calls), expected={"key": 2}) == entry and len(calls) == 3  # other inputs


def test_obtain_can_forbid_building_and_publish_nothing(tmp_path: Path) -> None:
    entry = tmp_path / "k"

    def forbid(reason: str | None) -> None:
        raise CacheError(f"not allowed ({reason})")

    with pytest.raises(CacheError, match=r"not allowed \(None\)"):
        obtain(entry, _builder([]), may_build=forbid)
    assert obtain(entry, lambda tmp: None) is None  # a build that exports nothing (fast_dev_run)
    assert not entry.exists() and [p.name for p in tmp_path.iterdir()] == [".locks"]


HOLD = """
import sys, time
from pathlib import Path
from lcdicd_zoo.store import key_lock
lock = key_lock(Path(sys.argv[1]))
lock.acquire()
print("held", flush=True)
time.sleep(60)
"""


def test_stale_temporaries_are_removed_but_not_a_live_writers(tmp_path: Path) -> None:
    """A killed run's ``<entry>.tmp-*`` is removed on the next run; one whose entry's lock a live process
    holds (it is writing it) is left alone; ``.partial`` (resumable checkpoints) is never a temporary."""
    area = tmp_path / "models"
    for name in ("a.tmp-host-4242-0f0f0f", "b.tmp-host-77-aaaaaa", "b.partial", "c.damaged-host-1-bbbbbb"):
        (area / name).mkdir(parents=True)
        (area / name / "half.pt").write_bytes(b"\0" * 10)
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(area / "b")], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        removed = clean_stale(area)
        assert sorted(p.name for p in removed) == ["a.tmp-host-4242-0f0f0f", "c.damaged-host-1-bbbbbb"]
        assert sorted(p.name for p in area.iterdir()) == [".locks", "b.partial", "b.tmp-host-77-aaaaaa"]
    finally:
        holder.kill()
        holder.wait()
    assert [p.name for p in clean_stale(area)] == ["b.tmp-host-77-aaaaaa"]  # its writer is gone now
    key_lock(area / "b").acquire(timeout=0)  # and the lock is free
