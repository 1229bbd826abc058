"""What every converter shares: its error, and strict reading of a dataset's folders and masks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from lcdicd_zoo.errors import UserError

#: file name endings read as images (lower case)
IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


class ConvertError(UserError, ValueError):
    """A dataset folder that does not have the layout its converter reads; the message names the path."""


def require_dir(path: Path, what: str) -> Path:
    if not path.is_dir():
        raise ConvertError(f"{path}: missing folder ({what})")
    return path


def list_images(
    folder: Path, what: str, exts: tuple[str, ...] = IMAGE_EXTS, *, subfolders: tuple[str, ...] = ()
) -> dict[str, Path]:
    """The image files of ``folder`` by file stem, sorted. Refused: a sub-folder (other than the
    ``subfolders`` named, which are left to the caller) or a file that is not an image of ``exts`` (an
    unknown file), and two files with one stem. Hidden files are ignored."""
    require_dir(folder, what)
    out: dict[str, Path] = {}
    for p in sorted(folder.iterdir()):
        if p.name.startswith(".") or (p.name in subfolders and p.is_dir()):
            continue
        if not p.is_file() or p.suffix.lower() not in exts:
            raise ConvertError(f"{p}: unknown file in {what} (expected only {', '.join(exts)} images)")
        if p.stem in out:
            raise ConvertError(f"{p}: two files with the stem {p.stem!r} in {what} (also {out[p.stem].name})")
        out[p.stem] = p
    return out


def match_stems(named: dict[str, dict[str, Path]], root: Path) -> list[str]:
    """The stems common to every group of ``named`` (a path prefix such as ``"mask/"`` -> stem -> file);
    a stem missing from a group is refused, naming the file that has no partner and the one expected."""
    stems = set().union(*(set(v) for v in named.values()))
    for stem in sorted(stems):
        missing = [prefix for prefix, files in named.items() if stem not in files]
        if missing:
            have = next(files[stem] for files in named.values() if stem in files)
            expected = " and ".join(f"{root / (prefix + stem)}.<ext>" for prefix in missing)
            raise ConvertError(f"{have}: no partner: expected {expected}")
    return sorted(stems)


def read_label_map(path: Path) -> np.ndarray:
    """A label / mask image as an int64 (H, W) array of its values.

    Palette PNGs give their indices, grey images (8 or 16 bit) their values, an RGB(A) image whose
    channels are equal its grey value; a colour image is refused (its colours are not labels).
    """
    try:
        with Image.open(path) as im:
            mode = im.mode
            arr = np.asarray(im)
    except (OSError, UnidentifiedImageError) as exc:
        raise ConvertError(f"{path}: mask cannot be decoded ({exc})") from None
    if mode in ("P", "L", "1", "I", "I;16", "I;16B", "I;16L", "LA", "PA"):
        arr = arr[..., 0] if arr.ndim == 3 else arr
        return arr.astype(np.int64)
    if mode in ("RGB", "RGBA") and arr.ndim == 3:
        rgb = arr[..., :3]
        if (rgb == rgb[..., :1]).all():
            return rgb[..., 0].astype(np.int64)
        raise ConvertError(
            f"{path}: mask is a colour image (mode {mode}); expected label values (a palette or grey image)"
        )
    raise ConvertError(f"{path}: mask has the unsupported image mode {mode!r}")


def read_colours(path: Path) -> np.ndarray:
    """An image's RGB colours, uint8 (H, W, 3), for colour-coded label maps."""
    try:
        with Image.open(path) as im:
            return np.asarray(im.convert("RGB"))
    except (OSError, UnidentifiedImageError) as exc:
        raise ConvertError(f"{path}: mask cannot be decoded ({exc})") from None
