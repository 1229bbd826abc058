"""``predict``: a detector on a user's images (odd ones included), with a folder or a benchmark as map."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from helpers import compose
from PIL import Image

from lcdicd_zoo.commands.predict import run as run_predict
from lcdicd_zoo.data.format_v1 import FormatError
from lcdicd_zoo.errors import ConfigError


def _map_folder(root: Path) -> Path:
    rng = np.random.default_rng(0)
    for i in range(3):
        root.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(root / f"m{i}.png"), rng.integers(0, 256, (24, 32, 3), dtype=np.uint8))
    return root


def _odd_queries(root: Path) -> dict[str, tuple[int, int]]:
    """A grey PNG, an RGBA PNG, a 16-bit PNG and a JPEG whose EXIF says "rotate 90 degrees" (stored
    32 wide x 24 high, shown 24 x 32); returns the (H, W) each must be read as."""
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(1)
    cv2.imwrite(str(root / "grey.png"), rng.integers(0, 256, (24, 32), dtype=np.uint8))
    cv2.imwrite(str(root / "rgba.png"), rng.integers(0, 256, (24, 32, 4), dtype=np.uint8))
    cv2.imwrite(str(root / "deep.png"), rng.integers(0, 65536, (24, 32, 3), dtype=np.uint16))
    exif = Image.Exif()
    exif[0x0112] = 6  # orientation: rotate 90 degrees clockwise to display
    Image.fromarray(rng.integers(0, 256, (24, 32, 3), dtype=np.uint8)).save(root / "exif.jpg", exif=exif)
    return {"grey": (24, 32), "rgba": (24, 32), "deep": (24, 32), "exif": (32, 24)}


def predict(tmp_path: Path, *overrides: str) -> dict:
    out = tmp_path / "run"
    return run_predict(compose("predict", [f"output_dir={out}", "eval.progress=false", *overrides]))


def test_random_on_odd_images(tmp_path: Path) -> None:
    sizes = _odd_queries(tmp_path / "q")
    result = predict(
        tmp_path, "method=random", f"query={tmp_path / 'q'}", f"map={_map_folder(tmp_path / 'm')}"
    )
    assert len(result["queries"]) == 4
    for stem, hw in sizes.items():
        qdir = tmp_path / "run" / stem
        assert np.load(qdir / "loc.npy").shape == hw
        assert cv2.imread(str(qdir / "overlay.png")).shape[0] == hw[0]
        record = json.loads((qdir / "changes.json").read_text())
        assert record["size"] == {"width": hw[1], "height": hw[0]} and record["hypotheses"] is None
        assert all(c["score"] >= record["threshold"]["value"] for c in record["changes"])
        scores = [c["score"] for c in record["changes"]]
        assert scores == sorted(scores, reverse=True) and "predict" in record["timings_ms"]


def test_lcdicd_retrieves_from_a_folder_map(tmp_path: Path) -> None:
    """The training-free feature: hypotheses are the map images, best first, with their NBNN score."""
    m = _map_folder(tmp_path / "m")
    q = tmp_path / "q.png"
    cv2.imwrite(str(q), cv2.imread(str(m / "m1.png")))
    predict(tmp_path, "feature=thumbnail", f"query={q}", f"map={m}", "eval.n_hypotheses=2")
    record = json.loads((tmp_path / "run" / "q" / "changes.json").read_text())
    hyps = record["hypotheses"]
    assert [h["rank"] for h in hyps] == [1, 2] and hyps[0]["map_image"].endswith("map/m1.png")
    assert hyps[0]["score"] <= hyps[1]["score"]  # NBNN distance: lower is better
    assert {"features", "lcd", "icd"} <= set(record["timings_ms"])


def test_a_benchmark_as_map(tmp_path: Path, small_benchmark: Path) -> None:
    q = small_benchmark / "img" / "query_0.png"
    predict(tmp_path, "feature=thumbnail", f"query={q}", f"map={small_benchmark}")
    hyps = json.loads((tmp_path / "run" / "query_0" / "changes.json").read_text())["hypotheses"]
    assert {Path(h["map_image"]).name for h in hyps} == {"map_0.png", "map_1.png", "map_2.png"}


@pytest.mark.parametrize(
    ("setup", "error", "message"),
    [
        (
            lambda q: (q / "broken.png").write_bytes(b"not an image"),
            FormatError,
            r"broken.png: image file cannot be decoded",
        ),
        (lambda q: (q / "notes.txt").write_text("x"), FormatError, r"notes.txt: not an image file"),
    ],
)
def test_unreadable_queries_are_refused(tmp_path: Path, setup, error, message: str) -> None:
    _odd_queries(tmp_path / "q")
    setup(tmp_path / "q")
    with pytest.raises(error, match=message):
        predict(tmp_path, "method=random", f"query={tmp_path / 'q'}", f"map={_map_folder(tmp_path / 'm')}")


def test_oracle_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="reads the ground truth"):
        predict(tmp_path, "method=oracle", f"query={tmp_path}", f"map={tmp_path}")


def test_a_card_experiment_picks_predicts_method() -> None:
    """``+experiment=zoo_<card>`` adds ``method=<its experiment's first method>`` (lcdicd_best runs
    lcdicd), unless the command line names a method; the pixel_diff card's ``method.pixel_diff.batched``
    becomes ``method.batched``; overrides without an experiment are not touched."""
    from lcdicd_zoo.cli import predict_overrides

    assert predict_overrides(["+experiment=zoo_lcdicd_best", "query=q", "--cfg", "job"]) == [
        "+experiment=zoo_lcdicd_best", "method=lcdicd", "query=q", "--cfg", "job"]  # fmt: skip
    # the card's settings of its method move to predict's one method node, or go with another method
    assert predict_overrides(["+experiment=zoo_pixel_diff"]) == [
        "+experiment=zoo_pixel_diff", "method=pixel_diff", "~method.pixel_diff",
        "method.batched=true"]  # fmt: skip
    assert predict_overrides(["+experiment=zoo_pixel_diff", "method=random"]) == [
        "+experiment=zoo_pixel_diff", "~method.pixel_diff", "method=random"]  # fmt: skip
    assert predict_overrides(["query=q"]) == ["query=q"]


SMALL_PARTS = ["eval.progress=false", "trainer.enable_progress_bar=false", "generic_ae.max_epochs=1",
               "generic_ae.module.net.channels=[8,8]", "generic_ae.module.net.input_size=[32,32]",
               "proposal_net.max_epochs=1", "place_net.max_epochs=1"]  # fmt: skip


@pytest.mark.parametrize("card", ["pixel_diff", "lcdicd_best"])
def test_predict_runs_a_zoo_card(card: str, real_pairs: Path, tmp_path: Path, monkeypatch) -> None:
    """``predict +experiment=zoo_<card>`` on the converted issue-25 fixture (its benchmark as map):
    the card's method and config (lcdicd_best: proposal=detector and feature=place_net, both trained
    on the fixture's train pairs), one query, its changes.json naming the method."""
    from helpers import run_cli

    query = real_pairs / "query" / "t1.png"
    out = tmp_path / "out"
    args = ["predict", f"+experiment=zoo_{card}", f"query={query}", f"map={real_pairs}", *SMALL_PARTS,
            f"hydra.run.dir={out}"]  # fmt: skip
    code, text = run_cli(args, tmp_path, monkeypatch, tmp_path / "cache")
    assert code == 0, text[-3000:]
    changes = json.loads((out / "t1" / "changes.json").read_text())
    assert changes["method"] == ("lcdicd" if card == "lcdicd_best" else card)
    assert changes["size"] == {"width": 64, "height": 48}
    if card == "lcdicd_best":
        assert "place_net: learns from the train pairs (one place each)" in text
