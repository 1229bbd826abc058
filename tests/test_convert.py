"""Every converter on a small dataset built here in its native layout and file names, and one bad
layout each (refused with the path); the CLI's ``convert <format> SRC DST`` and its exit status."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from helpers import compose
from PIL import Image

from lcdicd_zoo.commands.convert import run as run_convert
from lcdicd_zoo.data.convert import ConvertError
from lcdicd_zoo.data.format_v1 import Benchmark, load_benchmark
from lcdicd_zoo.data.masks import segmentation_mask

ROOT = Path(__file__).resolve().parents[1]


def _img(path: Path, h: int, w: int, seed: int = 0) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8))


def _grey(path: Path, values: np.ndarray, mode: str = "L") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    im = Image.fromarray(values.astype(np.uint8), mode="L")
    if mode == "P":
        im = im.convert("P")
        im.putpalette([c for i in range(256) for c in (i, 255 - i, (7 * i) % 256)])
        im = Image.fromarray(values.astype(np.uint8), mode="P")
        im.putpalette([c for i in range(256) for c in (i, 255 - i, (7 * i) % 256)])
    im.save(path)


def convert(fmt: str, src: Path, dst: Path, *overrides: str) -> tuple[Benchmark, dict]:
    cfg = compose(
        "convert",
        [f"converter={fmt}", f"convert.src={src}", f"convert.dst={dst}", f"output_dir={dst}_run", *overrides],
    )
    summary = run_convert(cfg)
    return load_benchmark(dst), summary


def _masks_of(bench: Benchmark, qid: int) -> list[np.ndarray]:
    q = bench.image(qid)
    return [segmentation_mask(a.segmentation, q.height, q.width) for a in bench.annotations_of(qid)]


# ---------------------------------------------------------------------------------------------- pairs


def make_pairs(src: Path, train_pairs: bool = False) -> None:
    """a: blob rows 2..5 x cols 3..8 (24 px) + the pixel (6, 9) touching it at a corner -> one
    8-connected component of 25 px, box [3, 2, 7, 5]; blob rows 20..24 x cols 30..37 (40 px), box
    [30, 20, 8, 5]; a 1-px speck at (0, 39). b (jpg images): an empty mask. train/: one image; with
    ``train_pairs`` also train/{t0,t1,mask}/: c, mask rows 1..3 x cols 1..4 (12 px, box [1, 1, 4, 3])
    and a 1-px speck at (29, 0); d, an empty mask."""
    for stem, ext in (("a", ".png"), ("b", ".jpg")):
        _img(src / "t0" / f"{stem}{ext}", 30, 40, 1)
        _img(src / "t1" / f"{stem}{ext}", 30, 40, 2)
    m = np.zeros((30, 40), np.uint8)
    m[2:6, 3:9] = 255
    m[6, 9] = 255
    m[20:25, 30:38] = 255
    m[0, 39] = 255
    _grey(src / "mask" / "a.png", m)
    _grey(src / "mask" / "b.png", np.zeros((30, 40)))
    _img(src / "train" / "x.png", 30, 40, 3)
    if train_pairs:
        for stem in ("c", "d"):
            _img(src / "train" / "t0" / f"{stem}.png", 30, 40, 4)
            _img(src / "train" / "t1" / f"{stem}.png", 30, 40, 5)
        m = np.zeros((30, 40), np.uint8)
        m[1:4, 1:5] = 255
        m[29, 0] = 255
        _grey(src / "train" / "mask" / "c.png", m)
        _grey(src / "train" / "mask" / "d.png", np.zeros((30, 40)))


def test_pairs(tmp_path: Path) -> None:
    make_pairs(tmp_path / "src")
    bench, summary = convert("pairs", tmp_path / "src", tmp_path / "out", "convert.min_area_px=2")
    assert bench.info["version"] == "1.1" and bench.info["source"]["format"] == "pairs"
    assert [len(bench.by_role(r)) for r in ("train", "map", "query")] == [1, 2, 2]
    qa = next(q for q in bench.by_role("query") if q.file_name == "query/a.png")
    anns = bench.annotations_of(qa.id)
    assert [a.bbox for a in anns] == [(3.0, 2.0, 7.0, 5.0), (30.0, 20.0, 8.0, 5.0)]
    assert [a.area for a in anns] == [25.0, 40.0] and {a.change for a in anns} == {"changed"}
    masks = _masks_of(bench, qa.id)
    assert masks[0].sum() == 25 and masks[0][6, 9] and masks[1][20:25, 30:38].all()
    assert summary["notes"]["components under min_area_px=2 dropped"] == 1
    ref = bench.image(bench.reference_of(qa.id))
    assert ref.file_name == "map/a.png" and ref.place == qa.place
    assert bench.train_pairs == []


def test_pairs_train_pairs(tmp_path: Path) -> None:
    """train/{t0,t1,mask}/ become train pairs (t1 the train query) under the query rule: pair c keeps
    its 12-px blob (box [1, 1, 4, 3], its RLE mask) and drops the speck (min_area_px=2, counted apart
    from the queries' drops); pair d has no change. The loose train image stays a train image."""
    make_pairs(tmp_path / "src", train_pairs=True)
    bench, summary = convert("pairs", tmp_path / "src", tmp_path / "out", "convert.min_area_px=2")
    assert bench.info["version"] == "1.3"
    names = sorted(im.file_name for im in bench.by_role("train"))
    assert names == ["train/t0/c.png", "train/t0/d.png", "train/t1/c.png", "train/t1/d.png", "train/x.png"]
    c, d = bench.train_pairs
    q, r = bench.image(c.query_id), bench.image(c.reference_id)
    assert (q.file_name, r.file_name, q.session, r.session) == (
        "train/t1/c.png",
        "train/t0/c.png",
        "t1",
        "t0",
    )
    (change,) = c.changes
    assert change.bbox == (1.0, 1.0, 4.0, 3.0) and change.area == 12.0 and change.change == "changed"
    assert bench.category_name(change.category_id) == "change" and d.changes == ()
    want = np.zeros((30, 40), bool)
    want[1:4, 1:5] = True
    np.testing.assert_array_equal(bench.train_pair_mask(c), want)
    notes = summary["notes"]
    assert notes["train pairs"] == 2 and notes["train pairs: components under min_area_px=2 dropped"] == 1
    assert notes["components under min_area_px=2 dropped"] == 1  # the queries' speck, as without train pairs


@pytest.mark.parametrize(
    ("breakage", "message"),
    [
        (
            lambda s: shutil.rmtree(s / "train" / "mask"),
            r"train: train pairs need t0/, t1/ and mask/ folders; "
            r"missing \['train/mask/'\]",
        ),
        (
            lambda s: (s / "train" / "mask" / "d.png").unlink(),
            r"train/t0/d.png: no partner: expected .*train/mask/d.<ext>",
        ),
        (
            lambda s: _img(s / "train" / "t0" / "d.png", 30, 41),
            r"train/t1/d.png: size mismatch: 40x30, its reference "
            r".*train/t0/d.png is 41x30",
        ),
        (
            lambda s: _grey(s / "train" / "mask" / "d.png", np.zeros((29, 40))),
            r"train/mask/d.png: size mismatch: "
            r"the mask is 40x29",
        ),
    ],
)
def test_pairs_bad_train_pairs(tmp_path: Path, breakage, message: str) -> None:
    make_pairs(tmp_path / "src", train_pairs=True)
    breakage(tmp_path / "src")
    with pytest.raises(ConvertError, match=message):
        convert("pairs", tmp_path / "src", tmp_path / "out")
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob("out.tmp-*"))


@pytest.mark.parametrize(
    ("breakage", "message"),
    [
        (lambda s: (s / "mask" / "b.png").unlink(), r"t0/b.jpg: no partner: expected .*mask/b.<ext>"),
        (
            lambda s: _grey(s / "mask" / "b.png", np.zeros((29, 40))),
            r"mask/b.png: size mismatch: the mask is 40x29",
        ),
        (lambda s: (s / "t1" / "notes.txt").write_text("x"), r"t1/notes.txt: unknown file in t1/"),
        (lambda s: _img(s / "t1" / "b.png", 30, 41), r"t1/b.png: two files with the stem 'b'"),
    ],
)
def test_pairs_bad_layouts(tmp_path: Path, breakage, message: str) -> None:
    make_pairs(tmp_path / "src")
    breakage(tmp_path / "src")
    with pytest.raises(ConvertError, match=message):
        convert("pairs", tmp_path / "src", tmp_path / "out")
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob("out.tmp-*"))


def make_levir(src: Path) -> None:
    """An A/B/label folder with split lists (LEVIR-CD / WHU-CD as BIT-CD and open-cd ship them): pairs
    p1 (40x30), p2 (20x16: another size), p3 and p4 (40x30). p1's label: rows 1..2 x cols 2..4 (6 px,
    box [2, 1, 3, 2]); p2's: the pixel (15, 19), box [19, 15, 1, 1]; p3, p4: empty.
    list/test.txt: p1.png, p2 (a stem); train.txt: p3.png; val.txt: p4.png."""
    sizes = {"p1": (30, 40), "p2": (16, 20), "p3": (30, 40), "p4": (30, 40)}
    for i, (stem, (h, w)) in enumerate(sizes.items()):
        _img(src / "A" / f"{stem}.png", h, w, 2 * i)
        _img(src / "B" / f"{stem}.png", h, w, 2 * i + 1)
        _grey(src / "label" / f"{stem}.png", np.zeros((h, w)))
    m = np.zeros((30, 40), np.uint8)
    m[1:3, 2:5] = 255
    _grey(src / "label" / "p1.png", m)
    m = np.zeros((16, 20), np.uint8)
    m[15, 19] = 255
    _grey(src / "label" / "p2.png", m)
    (src / "list").mkdir()
    (src / "list" / "test.txt").write_text("p1.png\np2\n\n")
    (src / "list" / "train.txt").write_text("# train split\np3.png\n")
    (src / "list" / "val.txt").write_text("p4.png\n")


def test_pairs_detects_a_b_label_and_honours_split_lists(tmp_path: Path) -> None:
    """A/B/label is detected; test.txt's p1, p2 become the map / query pairs (places 0, 1; p2 keeps its
    own size, 20x16), train.txt's p3 and val.txt's p4 train pairs (B the train query); the summary
    names the layout and counts the train pairs per list."""
    make_levir(tmp_path / "src")
    bench, summary = convert("pairs", tmp_path / "src", tmp_path / "out")
    queries = sorted(bench.by_role("query"), key=lambda q: q.file_name)
    assert [(q.file_name, q.width, q.height, q.place) for q in queries] == [
        ("query/p1.png", 40, 30, 0),
        ("query/p2.png", 20, 16, 1),
    ]
    assert [a.bbox for a in bench.annotations_of(queries[0].id)] == [(2.0, 1.0, 3.0, 2.0)]
    assert [a.bbox for a in bench.annotations_of(queries[1].id)] == [(19.0, 15.0, 1.0, 1.0)]
    assert bench.image(bench.reference_of(queries[1].id)).file_name == "map/p2.png"
    tps = [
        (bench.image(t.query_id).file_name, bench.image(t.reference_id).file_name) for t in bench.train_pairs
    ]
    assert tps == [("train/t1/p3.png", "train/t0/p3.png"), ("train/t1/p4.png", "train/t0/p4.png")]
    notes = summary["notes"]
    assert notes["train pairs from list/train.txt"] == 1 and notes["train pairs from list/val.txt"] == 1
    assert summary["remarks"] == [
        "layout: t0 = A/, t1 = B/, mask = label/; split lists list/train.txt, list/val.txt, list/test.txt"
    ]
    text = (tmp_path / "out_run" / "summary.md").read_text()
    assert "layout: t0 = A/, t1 = B/, mask = label/" in text and "resolution: 40x30 (" in text


def test_pairs_takes_folder_names_and_im1_im2_label(tmp_path: Path) -> None:
    """converter.t0/t1/mask name any three folders (here before/after/cm, no lists: every pair
    evaluated); im1/im2/label is detected as well."""
    make_levir(tmp_path / "src")
    shutil.rmtree(tmp_path / "src" / "list")
    for old, new in (("A", "before"), ("B", "after"), ("label", "cm")):
        (tmp_path / "src" / old).rename(tmp_path / "src" / new)
    named = "converter.t0=before", "converter.t1=after", "converter.mask=cm"
    bench, summary = convert("pairs", tmp_path / "src", tmp_path / "out", *named)
    assert len(bench.pairs) == 4 and bench.train_pairs == []
    assert summary["remarks"] == ["layout: t0 = before/, t1 = after/, mask = cm/"]
    for old, new in (("before", "im1"), ("after", "im2"), ("cm", "label")):
        (tmp_path / "src" / old).rename(tmp_path / "src" / new)
    bench, summary = convert("pairs", tmp_path / "src", tmp_path / "out2")
    assert len(bench.pairs) == 4 and summary["remarks"] == ["layout: t0 = im1/, t1 = im2/, mask = label/"]


def test_pairs_missing_mask_skip_counts_and_lists(tmp_path: Path) -> None:
    """missing_mask=skip: p1 and p3 without a label are left out (p1 listed in test.txt, p3 in
    train.txt), counted and listed in the summary by their B image; p2 and p4 convert. Under the
    default (error) the first missing label stops the run."""
    make_levir(tmp_path / "src")
    (tmp_path / "src" / "label" / "p1.png").unlink()
    (tmp_path / "src" / "label" / "p3.png").unlink()
    with pytest.raises(ConvertError, match=r"A/p1.png: no partner: expected .*label/p1.<ext>"):
        convert("pairs", tmp_path / "src", tmp_path / "out")
    bench, summary = convert("pairs", tmp_path / "src", tmp_path / "out", "converter.missing_mask=skip")
    assert [q.file_name for q in bench.by_role("query")] == ["query/p2.png"] and len(bench.train_pairs) == 1
    reason = "pairs without a mask (converter.missing_mask=skip)"
    src = tmp_path / "src"
    assert summary["left_out"] == {reason: [str(src / "B" / "p1.png"), str(src / "B" / "p3.png")]}
    assert summary["notes"][reason] == 2
    text = (tmp_path / "out_run" / "summary.md").read_text()
    assert f"**Left out: {reason}** (2)" in text and f"- `{src / 'B' / 'p3.png'}`" in text


def _rename(src: Path, old: str, new: str) -> None:
    (src / old).rename(src / new)


@pytest.mark.parametrize(
    ("breakage", "overrides", "message"),
    [
        (
            lambda s: _rename(s, "label", "gt"),
            (),
            r"src: no known pair layout: found folders \['A/', 'B/', 'gt/', 'list/'\]; "
            r"expected t0/t1/mask, A/B/label, im1/im2/label \(or name them: converter.t0=",
        ),
        (lambda s: None, ("converter.t0=A",), r"name all three folders or none, got \['A', None, None\]"),
        (
            lambda s: shutil.copytree(s / "A", s / "im1") and shutil.copytree(s / "B", s / "im2"),
            (),
            r"src: two pair layouts fit \(A/B/label and im1/im2/label\); name one",
        ),
        (
            lambda s: (s / "list" / "train.txt").write_text("p3.png\np9.png\n"),
            (),
            r"list/train.txt: line 2: 'p9.png' names no image of .*src/A/",
        ),
        (
            lambda s: (s / "list" / "val.txt").write_text("p4.png\np1.png\n"),
            (),
            r"list/test.txt: line 1: 'p1.png' is also in list/val.txt",  # read train, val, test
        ),
        (
            lambda s: (s / "list" / "val.txt").unlink(),
            (),
            r"A/p4.png: in no split list \(list/train.txt, list/test.txt\)",
        ),
        (lambda s: (s / "list" / "test.txt").unlink(), (), r"list: split lists without test.txt"),
        (
            lambda s: (s / "B" / "p2.png").unlink(),
            ("converter.missing_mask=skip",),
            r"A/p2.png: no partner: expected .*B/p2.<ext>",
        ),
        (
            lambda s: (s / "A" / "p3.png").unlink() or (s / "B" / "p3.png").unlink(),
            ("converter.missing_mask=skip",),
            r"label/p3.png: no partner: expected .*A/p3.<ext> and .*B/p3.<ext>",
        ),
        (
            lambda s: _img(s / "B" / "p2.png", 16, 21),
            (),
            r"B/p2.png: size mismatch: 21x16, its reference .*A/p2.png is 20x16",
        ),
    ],
    ids=["no layout", "some names", "two layouts", "list names a missing file", "listed twice",
         "unlisted", "no test list", "partner missing", "mask without images", "sizes in a pair"],
)  # fmt: skip
def test_pairs_bad_a_b_label(tmp_path: Path, breakage, overrides: tuple[str, ...], message: str) -> None:
    make_levir(tmp_path / "src")
    breakage(tmp_path / "src")
    with pytest.raises(ConvertError, match=message):
        convert("pairs", tmp_path / "src", tmp_path / "out", *overrides)
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob("out.tmp-*"))


def test_a_jpeg_mask_under_nonzero_warns_in_one_line(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """mask/b.jpg: a white square saved as JPEG; its edges decode to values between 0 and 255, which
    mask_rule=nonzero counts as changes: one warning line naming the file and the faint pixels
    (1..127, counted here from the decoded file). PNG masks and mask_rule=white: no warning."""
    make_pairs(tmp_path / "src")
    (tmp_path / "src" / "mask" / "b.png").unlink()
    m = np.zeros((30, 40), np.uint8)
    m[8:20, 10:30] = 255
    Image.fromarray(m, mode="L").save(tmp_path / "src" / "mask" / "b.jpg", quality=50)
    decoded = np.asarray(Image.open(tmp_path / "src" / "mask" / "b.jpg"))
    faint = int(((decoded > 0) & (decoded < 128)).sum())
    assert faint > 0  # the compression noise this warning is about
    with caplog.at_level("WARNING", logger="lcdicd_zoo.data.convert.pairs"):
        convert("pairs", tmp_path / "src", tmp_path / "out")
    lines = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert len(lines) == 1 and "\n" not in lines[0], lines
    assert f"1 JPEG mask(s) ({tmp_path / 'src' / 'mask' / 'b.jpg'})" in lines[0]
    assert f"{faint} pixels of value 1..127, becomes changes" in lines[0]
    caplog.clear()
    with caplog.at_level("WARNING", logger="lcdicd_zoo.data.convert.pairs"):
        convert("pairs", tmp_path / "src", tmp_path / "out2", "converter.mask_rule=white")
    assert not [r for r in caplog.records if r.levelname == "WARNING"]


def test_cli_arguments_become_quoted_overrides(tmp_path: Path) -> None:
    """``convert pairs SRC DST ...``: any path (a space, a comma, an equals sign, a quote) reaches the
    converter unchanged through Hydra's override parser."""
    from lcdicd_zoo.cli import convert_overrides

    src = tmp_path / "my src, it's=1"
    make_pairs(src)
    overrides = convert_overrides(["pairs", str(src), str(tmp_path / "o"), "convert.min_area_px=2"])
    assert overrides[0] == "converter=pairs" and overrides[-1] == "convert.min_area_px=2"
    cfg = compose("convert", [*overrides, f"output_dir={tmp_path / 'run'}"])
    assert cfg.convert.src == str(src)
    assert run_convert(cfg)["notes"]["annotations"] == 2


def test_cli_errors_exit_2_without_traceback(tmp_path: Path) -> None:
    make_pairs(tmp_path / "src")
    (tmp_path / "src" / "mask" / "a.png").unlink()
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "LCDICD_ZOO_CACHE": str(tmp_path / "c")}
    cmd = [sys.executable, "-m", "lcdicd_zoo", "convert", "pairs", str(tmp_path / "src"), str(tmp_path / "o")]
    bad = subprocess.run([*cmd, f"hydra.run.dir={tmp_path / 'run'}"], env=env, capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert bad.stderr.startswith("error: ") and "a.png: no partner" in bad.stderr
    usage = subprocess.run(cmd[:5], env=env, capture_output=True, text=True)
    assert usage.returncode == 2 and "usage: python -m lcdicd_zoo convert <format> SRC DST" in usage.stderr


# ------------------------------------------------------------------------------------------ VL-CMU-CD


def make_vl_raw(src: Path, split: bool = False) -> None:
    """Videos 000 (pair 00) and 001 (pairs 00, 01); GT palette values: 1 (not a change) in rows
    0..1, 3 (a change) in rows 4..6 x cols 2..5, 255 (sky, ignored) in row 9."""
    roots = [src / "train" / "000", src / "test" / "001"] if split else [src / "000", src / "001"]
    for r, video in enumerate(roots):
        for xx in ["00"] if r == 0 else ["00", "01"]:
            _img(video / "RGB" / f"1_{xx}.png", 10, 12, 1)
            _img(video / "RGB" / f"2_{xx}.png", 10, 12, 2)
            gt = np.zeros((10, 12))
            gt[0:2] = 1
            gt[4:7, 2:6] = 3
            gt[9] = 255
            _grey(video / "GT" / f"gt{xx}.png", gt, mode="P")


def test_vl_cmu_cd_raw(tmp_path: Path) -> None:
    make_vl_raw(tmp_path / "src")
    bench, summary = convert("vl_cmu_cd", tmp_path / "src", tmp_path / "out")
    assert len(bench.pairs) == 3 and not bench.by_role("train")
    for q in bench.by_role("query"):
        (ann,) = bench.annotations_of(q.id)
        assert ann.bbox == (2.0, 4.0, 4.0, 3.0) and bench.category_name(ann.category_id) == "class_3"
    assert summary["notes"]["GT pixels of value 255 (ignore) counted as unchanged"] == 3 * 12
    assert summary["notes"]["layout: raw"] == 1
    names = sorted(q.file_name for q in bench.by_role("query"))
    assert names == ["query/000_00.png", "query/001_00.png", "query/001_01.png"]


def test_vl_cmu_cd_raw_with_splits_and_class_names(tmp_path: Path) -> None:
    make_vl_raw(tmp_path / "src", split=True)
    bench, _ = convert("vl_cmu_cd", tmp_path / "src", tmp_path / "out", "+converter.class_names={3: barrier}")
    assert len(bench.by_role("train")) == 2 and len(bench.pairs) == 2
    assert {c.name for c in bench.categories} == {"barrier"}
    (tp,) = bench.train_pairs  # train/000's pair 00: 2_00 the train query, 1_00 its reference
    assert bench.image(tp.query_id).file_name == "train/t1/000_00.png"
    assert bench.image(tp.reference_id).file_name == "train/t0/000_00.png"
    (change,) = tp.changes
    assert change.bbox == (2.0, 4.0, 4.0, 3.0) and bench.category_name(change.category_id) == "barrier"


def test_vl_cmu_cd_raw_missing_t1(tmp_path: Path) -> None:
    make_vl_raw(tmp_path / "src")
    (tmp_path / "src" / "001" / "RGB" / "2_01.png").unlink()
    with pytest.raises(ConvertError, match=r"001/RGB/1_01.png: no partner: expected .*001/RGB/2_01.<ext>"):
        convert("vl_cmu_cd", tmp_path / "src", tmp_path / "out")


def make_vl_binary(src: Path) -> None:
    """test/: 000_1_00_0 (unrotated) and 000_1_00_1 (a rotated copy); train/: 001_1_00_0."""
    for split, stems in (("test", ["000_1_00_0", "000_1_00_1"]), ("train", ["001_1_00_0"])):
        for stem in stems:
            _img(src / split / "t0" / f"{stem}.png", 8, 8, 1)
            _img(src / split / "t1" / f"{stem}.png", 8, 8, 2)
            m = np.zeros((8, 8))
            m[1:3, 1:4] = 255
            _grey(src / split / "mask" / f"{stem}.png", m)


def test_vl_cmu_cd_binary(tmp_path: Path) -> None:
    make_vl_binary(tmp_path / "src")
    bench, summary = convert("vl_cmu_cd", tmp_path / "src", tmp_path / "out")
    assert len(bench.pairs) == 1 and len(bench.by_role("train")) == 2
    assert summary["notes"]["rotated copies left out (all_angles=false)"] == 1
    (ann,) = bench.annotations
    assert ann.bbox == (1.0, 1.0, 3.0, 2.0) and bench.category_name(ann.category_id) == "change"
    (tp,) = bench.train_pairs  # train/001_1_00_0, the same mask
    assert bench.image(tp.query_id).file_name == "train/t1/001_1_00_0.png"
    assert [a.bbox for a in tp.changes] == [(1.0, 1.0, 3.0, 2.0)] and tp.changes[0].segmentation
    bench2, _ = convert("vl_cmu_cd", tmp_path / "src", tmp_path / "out2", "converter.all_angles=true")
    assert len(bench2.pairs) == 2


def test_vl_cmu_cd_binary_unknown_name(tmp_path: Path) -> None:
    make_vl_binary(tmp_path / "src")
    for k in ("t0", "t1", "mask"):
        _img(tmp_path / "src" / "test" / k / "frame.png", 8, 8)
    with pytest.raises(ConvertError, match=r"test/t0/frame.png: unknown file name"):
        convert("vl_cmu_cd", tmp_path / "src", tmp_path / "out")


# ------------------------------------------------------------------------------------------------ PCD


def make_pcd(src: Path) -> None:
    """GSV indices 0..9 and TSUNAMI 12, 13; mask: black (change) in rows 0..1 x cols 0..2."""
    for subset, indices in (("GSV", range(10)), ("TSUNAMI", (12, 13))):
        for i in indices:
            _img(src / subset / "t0" / f"{i:08d}.jpg", 6, 16, i)
            _img(src / subset / "t1" / f"{i:08d}.jpg", 6, 16, i + 1)
            m = np.full((6, 16), 255)
            m[0:2, 0:3] = 0
            _grey(src / subset / "mask" / f"{i:08d}.png", m)


def test_pcd_all_pairs_and_fold(tmp_path: Path) -> None:
    """fold 1 holds 2 <= index mod 10 < 4: GSV 2, 3 and TSUNAMI 12, 13 -> 4 pairs; 8 GSV pairs train."""
    make_pcd(tmp_path / "src")
    bench, _ = convert("pcd", tmp_path / "src", tmp_path / "out")
    assert len(bench.pairs) == 12 and {a.bbox for a in bench.annotations} == {(0.0, 0.0, 3.0, 2.0)}
    fold, _ = convert("pcd", tmp_path / "src", tmp_path / "fold1", "converter.fold=1")
    names = sorted(q.file_name for q in fold.by_role("query"))
    assert names == [f"query/GSV/{i:08d}.jpg" for i in (2, 3)] + [
        f"query/TSUNAMI/{i:08d}.jpg" for i in (12, 13)
    ]
    assert len(fold.by_role("train")) == 16
    assert len(fold.train_pairs) == 8 and bench.train_pairs == []  # fold: null has no train split
    for tp in fold.train_pairs:
        q, r = fold.image(tp.query_id), fold.image(tp.reference_id)
        assert q.file_name.replace("/t1/", "/t0/") == r.file_name and q.file_name.startswith("train/GSV/t1/")
        assert [a.bbox for a in tp.changes] == [(0.0, 0.0, 3.0, 2.0)]


def test_pcd_missing_subset(tmp_path: Path) -> None:
    make_pcd(tmp_path / "src")
    shutil.rmtree(tmp_path / "src" / "TSUNAMI" / "mask")
    with pytest.raises(ConvertError, match=r"TSUNAMI/mask: missing folder"):
        convert("pcd", tmp_path / "src", tmp_path / "out")


# ------------------------------------------------------------------------------------------ ChangeSim


def _changesim_values() -> np.ndarray:
    """55 = new floor (appeared), 123 = missing box (disappeared), 153 = rotated wall (changed),
    226 = replaced vehicle (replaced); 5 = static floor (no change)."""
    v = np.full((12, 16), 5)
    v[0:2, 0:3] = 55
    v[4:6, 4:8] = 123
    v[8:10, 0:2] = 153
    v[8:12, 10:16] = 226
    return v


def make_changesim(src: Path, colour: bool = False) -> None:
    seq = src / "Query" / "Query_Seq_Test" / "Warehouse_6" / "Seq_0"
    _img(seq / "rgb" / "0.png", 12, 16, 1)
    _img(seq / "t0" / "rgb" / "0.png", 12, 16, 2)
    (seq / "pose").mkdir(parents=True)
    (seq / "pose" / "0.txt").write_text("0 0 0 0 0 0 1\n")
    values = _changesim_values()
    if colour:
        table = np.stack([np.arange(256), (np.arange(256) * 3) % 256, 255 - np.arange(256)], 1)
        (src / "idx2color.txt").write_text("".join(f"[{r} {g} {b}]\n" for r, g, b in table))
        (seq / "change_segmentation").mkdir(parents=True)
        cv2.imwrite(str(seq / "change_segmentation" / "0.png"), table[values][..., ::-1].astype(np.uint8))
    else:
        _grey(seq / "change_segmentation" / "0.png", values)
    train = src / "Query" / "Query_Seq_Train" / "Warehouse_0" / "Seq_0"
    _img(train / "rgb" / "0.png", 12, 16, 3)
    _img(train / "t0" / "rgb" / "0.png", 12, 16, 4)
    v = np.full((12, 16), 5)
    v[2:5, 6:9] = 123  # a missing box: disappeared, box [6, 2, 3, 3]
    if colour:
        (train / "change_segmentation").mkdir(parents=True)
        cv2.imwrite(str(train / "change_segmentation" / "0.png"), table[v][..., ::-1].astype(np.uint8))
    else:
        _grey(train / "change_segmentation" / "0.png", v)


@pytest.mark.parametrize("colour", [False, True])
def test_changesim(tmp_path: Path, colour: bool) -> None:
    make_changesim(tmp_path / "src", colour)
    bench, _ = convert("changesim", tmp_path / "src", tmp_path / "out")
    got = sorted((bench.category_name(a.category_id), a.change, a.bbox) for a in bench.annotations)
    assert got == [
        ("box", "disappeared", (4.0, 4.0, 4.0, 2.0)),
        ("floor", "appeared", (0.0, 0.0, 3.0, 2.0)),
        ("vehicle", "replaced", (10.0, 8.0, 6.0, 4.0)),
        ("wall", "changed", (0.0, 8.0, 2.0, 2.0)),
    ]
    assert len(bench.by_role("train")) == 2 and len(bench.pairs) == 1
    (tp,) = bench.train_pairs
    assert bench.image(tp.query_id).file_name == "train/Warehouse_0_Seq_0_0.png"
    assert bench.image(tp.reference_id).file_name == "train/Warehouse_0_Seq_0_t0_0.png"
    got = [(bench.category_name(a.category_id), a.change, a.bbox) for a in tp.changes]
    assert got == [("box", "disappeared", (6.0, 2.0, 3.0, 3.0))]


def test_changesim_train_sequence_needs_its_change_maps(tmp_path: Path) -> None:
    make_changesim(tmp_path / "src")
    shutil.rmtree(tmp_path / "src/Query/Query_Seq_Train/Warehouse_0/Seq_0/change_segmentation")
    with pytest.raises(ConvertError, match=r"Seq_0/change_segmentation: missing folder"):
        convert("changesim", tmp_path / "src", tmp_path / "out")
    bench, _ = convert("changesim", tmp_path / "src", tmp_path / "out", "converter.include_train=false")
    assert bench.train_pairs == [] and not bench.by_role("train")


def test_changesim_unknown_change_type(tmp_path: Path) -> None:
    make_changesim(tmp_path / "src")
    v = _changesim_values()
    v[0, 15] = 255
    _grey(tmp_path / "src/Query/Query_Seq_Test/Warehouse_6/Seq_0/change_segmentation/0.png", v)
    with pytest.raises(ConvertError, match=r"change_segmentation/0.png: value 255 has change type 5"):
        convert("changesim", tmp_path / "src", tmp_path / "out")


# ----------------------------------------------------------------------------------------------- NCLT


def make_nclt(src: Path) -> dict[str, list[int]]:
    """Map session 2012-01-08 at x = 0, 10, 20 (yaw 0); query session 2012-02-04 at x = 1 (-> the
    first map image), x = 11 with yaw 1.6 rad (92 deg: none within 30 deg), x = 50 (none within 5 m).
    Images 8 wide x 6 high; poses every 0.05 s around each image's time."""
    poses = {"2012-01-08": [(0, 0.0), (10, 0.0), (20, 0.0)], "2012-02-04": [(1, 0.0), (11, 1.6), (50, 0.0)]}
    utimes = {}
    for s, (date, pts) in enumerate(poses.items()):
        rows, utimes[date] = [], []
        for k, (x, yaw) in enumerate(pts):
            u = 1_000_000_000 * (s + 1) + 1_000_000 * k
            utimes[date].append(u)
            _img(src / date / "lb3" / "Cam5" / f"{u}.tiff", 6, 8, 10 * s + k)
            rows += [f"{u + d},{x},0,0,0,0,{yaw}" for d in (-50_000, 20_000)]
        (src / "ground_truth").mkdir(exist_ok=True)
        (src / "ground_truth" / f"groundtruth_{date}.csv").write_text(
            "nan,nan,nan,nan,nan,nan,nan\n" + "\n".join(rows)
        )
    return utimes


def test_nclt_lcd_only(tmp_path: Path) -> None:
    utimes = make_nclt(tmp_path / "src")
    bench, summary = convert("nclt", tmp_path / "src", tmp_path / "out")
    assert not bench.changes_annotated and not bench.annotations and len(bench.pairs) == 1
    (q,) = bench.by_role("query")
    ref = bench.image(bench.reference_of(q.id))
    assert q.file_name == f"query/2012-02-04/Cam5_{utimes['2012-02-04'][0]}.png"
    assert ref.file_name == f"map/2012-01-08/Cam5_{utimes['2012-01-08'][0]}.png" and ref.place == q.place
    assert (q.width, q.height) == (6, 8)  # rotated by 90 degrees
    src_img = cv2.imread(str(tmp_path / "src/2012-02-04/lb3/Cam5" / f"{utimes['2012-02-04'][0]}.tiff"))
    assert (bench.load_image(q.id) == cv2.rotate(src_img, cv2.ROTATE_90_CLOCKWISE)[..., ::-1]).all()
    assert summary["notes"]["query images with no map image within 5 m, 30 deg left out"] == 2
    assert summary["notes"]["pose rows with NaN left out (2012-01-08)"] == 1


def test_nclt_train_images_get_places_from_their_poses(tmp_path: Path) -> None:
    """Train sessions 2012-03-01 at x = 1 and 31, 2012-04-01 at x = 2 (5-m cells: the map's x = 0, 10,
    20 are cells 0, 2, 4 -> places 0, 1, 2): x = 1 and x = 2 lie in cell 0 -> place 0 (the map's),
    x = 31 in cell 6, which no map image is in -> place 3. So place_net has a place seen in two
    sessions (place 0) and learns from the places, not from train pairs (NCLT has none)."""
    from lcdicd_zoo.models.place_net.crops import place_groups

    make_nclt(tmp_path / "src")
    for s, (date, xs) in enumerate((("2012-03-01", (1, 31)), ("2012-04-01", (2,)))):
        rows = []
        for k, x in enumerate(xs):
            u = 1_000_000_000 * (s + 3) + 1_000_000 * k
            _img(tmp_path / "src" / date / "lb3" / "Cam5" / f"{u}.tiff", 6, 8, 40 + k)
            rows += [f"{u + d},{x},0,0,0,0,0.0" for d in (-50_000, 20_000)]
        (tmp_path / "src" / "ground_truth" / f"groundtruth_{date}.csv").write_text("\n".join(rows))
    trains = "converter.train_sessions=[2012-03-01,2012-04-01]"
    bench, _ = convert(
        "nclt", tmp_path / "src", tmp_path / "out", "converter.query_sessions=[2012-02-04]", trains
    )
    places = [(r.session, r.place) for r in sorted(bench.by_role("train"), key=lambda r: r.id)]
    assert places == [("2012-03-01", 0), ("2012-03-01", 3), ("2012-04-01", 0)]
    assert sorted(r.place for r in bench.by_role("map")) == [0, 1, 2]
    assert place_groups(bench)[2] == "places"


def test_nclt_with_imported_coco_annotations(tmp_path: Path) -> None:
    utimes = make_nclt(tmp_path / "src")
    u = utimes["2012-02-04"][0]
    coco = {
        "images": [{"id": 7, "file_name": f"images/Cam5_{u}.png", "width": 6, "height": 8}],
        "categories": [{"id": 1, "name": "bike"}],
        "annotations": [
            {
                "id": 1,
                "image_id": 7,
                "category_id": 1,
                "bbox": [1, 2, 3, 4],
                "area": 12,
                "segmentation": [[1, 2, 4, 2, 4, 6, 1, 6]],
                "attributes": {"change": "appeared"},
            },
        ],
    }
    (tmp_path / "coco.json").write_text(json.dumps(coco))
    bench, _ = convert(
        "nclt", tmp_path / "src", tmp_path / "out", f"converter.annotations={tmp_path / 'coco.json'}"
    )
    (ann,) = bench.annotations
    assert bench.changes_annotated and ann.change == "appeared" and ann.bbox == (1.0, 2.0, 3.0, 4.0)
    assert segmentation_mask(ann.segmentation, 8, 6).sum() == 12
    coco["images"][0]["file_name"] = "Cam5_123.png"
    (tmp_path / "coco.json").write_text(json.dumps(coco))
    with pytest.raises(ConvertError, match=r"coco.json: images id=7 \('Cam5_123'\) is no converted query"):
        convert(
            "nclt", tmp_path / "src", tmp_path / "out2", f"converter.annotations={tmp_path / 'coco.json'}"
        )


def test_nclt_missing_ground_truth(tmp_path: Path) -> None:
    make_nclt(tmp_path / "src")
    (tmp_path / "src" / "ground_truth" / "groundtruth_2012-02-04.csv").unlink()
    with pytest.raises(ConvertError, match=r"groundtruth_2012-02-04.csv: missing ground truth of 2012-02-04"):
        convert("nclt", tmp_path / "src", tmp_path / "out")
