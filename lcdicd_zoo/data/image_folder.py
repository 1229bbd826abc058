"""A plain folder of images as a map: the format-v1 folder ``predict`` builds from a user's photos.

The images are read as everything else is (:func:`~lcdicd_zoo.data.format_v1.read_rgb`: grey images
become three equal channels, an alpha channel is dropped, 16-bit images are scaled to 8 bits, EXIF
orientation is applied); a file that does not decode is refused by name. Each image is listed twice,
as ``map`` (the database) and as ``train`` (so a generic AE can be trained on the map when nothing
else is given). The folder links to the images (a copy where links are not possible) and its
``annotations.json`` depends only on their names, sizes and bytes, so the model cache finds the same
models for the same photos.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

from lcdicd_zoo.data.format_v1 import (
    ANNOTATIONS_FILE,
    Benchmark,
    FormatError,
    ImageRecord,
    load_benchmark,
    make_benchmark,
    read_rgb,
    write_annotations,
)

IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def image_files(path: Path, what: str, *, recursive: bool = False) -> list[Path]:
    """``path`` itself when it is a file, else the image files of the folder (sorted; hidden files and
    folders ignored); a file of another kind is refused by name, and so is a sub-folder unless
    ``recursive`` (then its images are listed too, in path order; links to folders are refused)."""
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise FormatError(f"{path}: {what} not found (an image file or a folder of images)")
    files = _images_in(path, what, recursive)
    if not files:
        raise FormatError(f"{path}: no images in the {what} folder")
    return files


def _images_in(folder: Path, what: str, recursive: bool) -> list[Path]:
    files = []
    for p in sorted(folder.iterdir()):
        if p.name.startswith("."):
            continue
        if recursive and p.is_dir() and p.is_symlink():
            raise FormatError(f"{p}: a link to a folder ({what} folders are walked without following them)")
        if recursive and p.is_dir():
            files.extend(_images_in(p, what, recursive))
            continue
        if not p.is_file() or p.suffix.lower() not in IMAGE_EXTS:
            raise FormatError(
                f"{p}: not an image file ({what} folders hold only {', '.join(IMAGE_EXTS)} files)"
            )
        files.append(p)
    return files


def _digest(files: list[Path]) -> str:
    h = hashlib.sha256()
    for p in files:
        h.update(p.name.encode())
        h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()[:16]


def folder_map(folder: Path, root: Path) -> Benchmark:
    """The format-v1 folder at ``root`` for the images of ``folder`` (map and train roles); refused
    when ``folder`` holds anything but decodable images. A benchmark folder is read as it is."""
    if (folder / ANNOTATIONS_FILE).is_file():
        return load_benchmark(folder)
    files = image_files(folder, "map")
    root.mkdir(parents=True, exist_ok=True)
    images = []
    for i, p in enumerate(files):
        h, w = read_rgb(p, context="map image").shape[:2]
        name = f"map/{p.name}"
        dst = root / name
        dst.parent.mkdir(parents=True, exist_ok=True)
        if dst.is_symlink() or dst.exists():
            dst.unlink()
        try:
            os.symlink(p.resolve(), dst)
        except OSError:
            shutil.copyfile(p, dst)
        images.append(ImageRecord(i + 1, name, w, h, "map", i, "map"))
        images.append(ImageRecord(len(files) + i + 1, name, w, h, "map", None, "train"))
    info = {"name": f"map-{folder.name}", "images_sha256": _digest(files)}
    bench = make_benchmark(root, info, images, [], [], [])
    write_annotations(bench, root)
    return load_benchmark(root, check_images=False)  # every image was decoded above
