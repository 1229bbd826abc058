"""The written-output contract (docs/architecture.md §9.1): what a command may write and replace.

A command writes a folder the user named (``convert``'s DST, ``data.export_dir``, ``export out=``,
``SLAMMap.save``) into a temporary sibling of its own (``.<name>.tmp-<pid>-<random>``) and publishes
it by one rename. It replaces an existing folder only when that folder is empty or is its own kind
of output holding nothing it did not write: :data:`MARKER`, written last into such a folder, names
the kind and lists every file (an output with a record of its own, an export's or a saved map's
manifest, is recognised by that instead).
A folder that is the source, inside it or around it is refused before any work. Nothing temporary
(``.tmp-``, ``.old-``) is left behind on success or failure.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from lcdicd_zoo.errors import UserError

#: written last into every folder a command publishes: ``{"written_by": <kind>, "files": [...]}``
MARKER = ".lcdicd_zoo-output.json"


def check_apart(src: Path, dst: Path, what: str) -> None:
    """Refuse ``dst`` when it is ``src``, lies inside it or holds it (symbolic links followed): writing
    there would change the source, and replacing it would delete the source."""
    s, d = Path(src).expanduser().resolve(), Path(dst).expanduser().resolve()
    if d == s:
        raise UserError(f"{what}: {dst} is the source folder {src} itself; name another folder")
    if s in d.parents:
        raise UserError(f"{what}: {dst} lies inside the source folder {src}; name a folder outside it")
    if d in s.parents:
        raise UserError(
            f"{what}: {dst} holds the source folder {src} (replacing it would delete the source); "
            "name a folder outside it"
        )


def _written(folder: Path) -> list[str]:
    """Every file and link under ``folder`` (relative, POSIX, sorted), the marker excluded."""
    return sorted(
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if (p.is_symlink() or not p.is_dir()) and p.name != MARKER
    )


def marked_files(folder: Path, kind: str) -> set[str] | None:
    """The files :data:`MARKER` of ``kind`` in ``folder`` lists; None when there is no such marker."""
    try:
        marker = json.loads((folder / MARKER).read_text(encoding="utf-8"))
        return set(marker["files"]) if marker.get("written_by") == kind else None
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None


def why_not_replaceable(
    dst: Path, kind: str, own_files: Callable[[Path], set[str] | None] | None = None
) -> str | None:
    """None when a new output of ``kind`` may take ``dst``'s place: ``dst`` is missing, an empty folder,
    or ``kind``'s own output holding no file but those its record lists (``own_files(dst)``; by default
    its :data:`MARKER`); else what stands in the way, as a clause starting with ``dst``."""
    if dst.is_symlink():
        return f"{dst} is a symbolic link; name the folder itself"
    if not dst.exists():
        return None
    if not dst.is_dir():
        return f"{dst} is a file, not a folder"
    if not any(dst.iterdir()):
        return None
    listed = own_files(dst) if own_files is not None else marked_files(dst, kind)
    if listed is None:
        record = f" (no {MARKER} of {kind} in it)" if own_files is None else ""
        return f"{dst} is not empty and is not a folder {kind} wrote{record}"
    extra = [f for f in _written(dst) if f not in listed]
    if extra:
        return f"{dst} holds {extra[0]}, which {kind} did not write (replacing the folder would delete it)"
    return None


def temp_folder(dst: Path) -> Path:
    """A new, empty sibling folder of ``dst`` to write into (``dst``'s parents are created)."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f".{dst.name}.tmp-{os.getpid()}-", dir=dst.parent))


def publish(tmp: Path, dst: Path, kind: str | None) -> Path:
    """Write the marker of ``kind`` into ``tmp`` (None: no marker, the output keeps a record of its own)
    and rename ``tmp`` to ``dst``. A ``dst`` already there (checked with :func:`why_not_replaceable` by
    the caller) is renamed aside first and removed after, or put back when the rename fails. ``tmp`` is
    removed on failure."""
    aside: Path | None = None
    published = False
    try:
        if kind is not None:
            listing = {"written_by": kind, "files": _written(tmp)}
            (tmp / MARKER).write_text(json.dumps(listing, indent=1) + "\n", encoding="utf-8")
        if dst.is_dir() and not dst.is_symlink() and not any(dst.iterdir()):
            dst.rmdir()  # an empty folder the user made for it: nothing is lost
        elif dst.exists() or dst.is_symlink():
            aside = Path(tempfile.mkdtemp(prefix=f".{dst.name}.old-{os.getpid()}-", dir=dst.parent))
            dst.rename(aside / dst.name)
        tmp.rename(dst)
        published = True
    except BaseException:
        if aside is not None and (aside / dst.name).exists():
            (aside / dst.name).rename(dst)  # the previous output goes back where it was
        raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if aside is not None and (published or not (aside / dst.name).exists()):
            shutil.rmtree(aside, ignore_errors=True)  # never while it still holds the previous output
    return dst
