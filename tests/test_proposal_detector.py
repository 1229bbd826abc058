# ruff: noqa: E501 - the table of refused records reads best one case per line
"""``proposal=detector`` and ``proposal_net``; format 1.2 train object boxes and the generator's."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import write_small_benchmark
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import FormatError, load_benchmark, required_version, write_benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.models.proposal_net.torch_model import Heads, ObjectnessNet, decode
from lcdicd_zoo.models.proposal_net.trainable import targets
from lcdicd_zoo.proposals import prepare_proposal, proposal_boxes
from lcdicd_zoo.proposals.base import grid5_rows
from lcdicd_zoo.proposals.detector import DetectorProposals
from lcdicd_zoo.store.keys import fingerprint
from lcdicd_zoo.training import find_or_fit

TINY_NET = [
    "proposal_net.max_epochs=1",
    "proposal_net.batch_size=4",
    "proposal_net.module.net.channels=[8,8]",
    "proposal_net.module.net.head_channels=8",
    "proposal_net.module.net.input_size=[32,48]",
]


def _write(root: Path, data: dict) -> None:
    (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")


def _with_train_box(data: dict, change: object = None) -> dict:
    d = copy.deepcopy(data)
    d["info"]["version"] = "1.2"
    d["annotations"].append(
        {
            "id": 99,
            "image_id": 1,
            "category_id": 1,
            "bbox": [1.0, 2.0, 5.0, 4.0],
            "area": 20.0,
            "change": change,
        }
    )
    return d


# ------------------------------------------------------------------------------------ format 1.2


def test_train_boxes_with_change_null_read_and_round_trip(tmp_path: Path) -> None:
    root = tmp_path / "b"
    _write(root, _with_train_box(write_small_benchmark(root)))
    bench = load_benchmark(root)
    (box,) = bench.annotations_of(1)
    assert box.change is None and box.bbox == (1.0, 2.0, 5.0, 4.0)
    assert bench.object_annotations == [box] and box not in bench.change_annotations
    assert required_version(bench.info, bench.annotations) == "1.2"
    again = write_benchmark(bench, tmp_path / "copy")
    assert again == bench and again.info["version"] == "1.2"


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["annotations"][0].update(change=None), r"annotations\[0\] \(id=1\), field 'change': image 20 is a query"),
        (lambda d: d["annotations"][-1].update(change="appeared"), r"annotations\[3\] \(id=99\), field 'change': image 1 is a train image.*got 'appeared'"),
        (lambda d: d["info"].update(version="1.1"), r"annotations\[3\] \(id=99\), field 'change': .*need info.version '1.2'"),
        (lambda d: d["annotations"][-1].update(image_id=10), r"annotations\[3\] \(id=99\), field 'image_id': image 10 has role 'map'"),
        (lambda d: d["annotations"][-1].update(bbox=[30.0, 2.0, 50.0, 4.0]), r"annotations\[3\] \(id=99\), field 'bbox': .*outside image 1"),
    ],
)  # fmt: skip
def test_the_reader_refuses_misplaced_change_kinds(tmp_path: Path, edit, message: str) -> None:
    root = tmp_path / "b"
    data = _with_train_box(write_small_benchmark(root))
    edit(data)
    _write(root, data)
    with pytest.raises(FormatError, match=message) as err:
        load_benchmark(root)
    assert str(root / "annotations.json") in str(err.value) and "\n" not in str(err.value)


def test_generator_train_boxes_are_inside_their_images_and_deterministic(
    tiny_benchmark, tmp_path: Path
) -> None:
    from lcdicd_zoo.data.synthetic import generate_benchmark, preset_config

    bench = tiny_benchmark
    objects = bench.object_annotations
    assert objects and bench.info["version"] == "1.3"  # 1.2's object boxes and 1.3's train pairs
    assert bench.info["train_object_boxes"] == len(objects)
    for a in objects:
        im = bench.image(a.image_id)
        x, y, w, h = a.bbox
        assert im.role == "train" and a.change is None
        assert 0 <= x and 0 <= y and x + w <= im.width and y + h <= im.height and w >= 4 and h >= 4
    # the queries' annotations come first, numbered as before; the train boxes after them
    n_changes = len(bench.change_annotations)
    assert [a.id for a in bench.annotations] == list(range(1, len(bench.annotations) + 1))
    assert all(a.change is not None for a in bench.annotations[:n_changes])
    again = generate_benchmark(preset_config("tiny"), tmp_path / "again")
    assert again.object_annotations == objects


# ------------------------------------------------------------------------------------ the network


def test_targets_and_decode_round_trip_a_box() -> None:
    """A box's targets, fed back as the heads' values, decode to the same box (in input pixels)."""
    box = np.array([[8.25, 4.5, 20.75, 12.0]], np.float32)  # in output cells of a 16 x 24 grid
    t = targets(box, (16, 24))
    assert t["centre"].sum() == 1 and t["heat"].max() == 1.0
    i, j = (int(v) for v in torch.nonzero(t["centre"])[0])
    assert (i, j) == (8, 14)
    logit = torch.where(t["heat"] == 1, 10.0, -10.0)[None, None]
    heads = Heads(logit, t["size"][None], t["offset"][None])
    boxes, scores = decode(heads, 0, 5)
    assert torch.allclose(boxes[0], torch.from_numpy(box[0]) * 4, atol=1e-4) and scores[0] > 0.99


def _stub(proposal: DetectorProposals, boxes: list[list[float]], scores: list[float]) -> DetectorProposals:
    """The proposal with its network's raw detections replaced by fixed ones."""
    object.__setattr__(proposal, "_net", object())
    object.__setattr__(proposal, "_weights_id", "stub")
    fixed = (torch.tensor(boxes, dtype=torch.float64), torch.tensor(scores, dtype=torch.float64))
    object.__setattr__(proposal, "detections", lambda image: fixed)
    return proposal


def test_post_processing_is_grid5_then_thresholded_nms_top_k_boxes() -> None:
    cfg = compose("eval", ["proposal=detector", "proposal.top_k=2", "proposal.score_threshold=0.3"])
    proposal = _stub(
        instantiate(cfg.proposal),
        [
            [0, 0, 10, 10],
            [1, 1, 10, 10],
            [20, 20, 30, 30],
            [40, 5, 70, 20],
            [50, 50, 60, 60],
            [-5, 70, 12, 90],
        ],
        [0.9, 0.8, 0.2, 0.5, 0.4, 0.7],
    )
    got = proposal_boxes(proposal, torch.zeros(3, 80, 100))
    # box 1 overlaps box 0 by IoU 0.81 (dropped by NMS), box 2 is below the threshold; of the rest
    # (0: 0.9, 5: 0.7, 3: 0.5, 4: 0.4) the best two: box 0 and box 5, clipped to the image (x0 = 0, y1 = 80)
    want = torch.tensor([*grid5_rows(100, 80), [0, 0, 10, 10], [0, 70, 12, 80]])
    assert torch.equal(got, want.to(got.dtype))
    top0 = _stub(
        instantiate(compose("eval", ["proposal=detector", "proposal.top_k=0"]).proposal),
        [[0, 0, 5, 5]],
        [1.0],
    )
    assert torch.equal(proposal_boxes(top0, torch.zeros(3, 80, 100)), torch.tensor(grid5_rows(100, 80)))


def test_a_tiny_proposal_net_trains_and_a_weights_file_round_trips(tiny_benchmark, tmp_path: Path) -> None:
    """One real (tiny) fit through the Trainer, found again in the cache; its state dict as
    ``proposal.weights=<file>`` gives the same boxes; eval composes and runs with proposal=detector."""
    cfg = compose("eval", ["proposal=detector", *TINY_NET, "trainer.enable_progress_bar=false"])
    context = RunContext(
        seed=0,
        work_dir=tmp_path / "work",
        trainer=to_plain(cfg.trainer),
        cache_dir=str(tmp_path / "cache"),
        fit_or_load=find_or_fit,
    )
    trained = instantiate(cfg.proposal)
    prepare_proposal(trained, tiny_benchmark, context)
    assert len(list((tmp_path / "cache" / "models" / "proposal_net").glob("[0-9a-f]*"))) == 1
    query = tiny_benchmark.by_role("query")[0]
    image = to_tensor(tiny_benchmark.load_image(query))
    boxes = proposal_boxes(trained, image)
    assert torch.equal(boxes[:6], torch.tensor(grid5_rows(image.shape[-1], image.shape[-2])).to(boxes.dtype))
    assert 6 <= len(boxes) <= 6 + cfg.proposal.top_k
    again = instantiate(cfg.proposal)  # found in the cache now: nothing trained
    prepare_proposal(again, tiny_benchmark, context)
    assert torch.equal(proposal_boxes(again, image), boxes)
    path = tmp_path / "net.pt"
    torch.save(trained._net.state_dict(), path)
    from_file = instantiate(
        compose("eval", ["proposal=detector", *TINY_NET, f"proposal.weights={path}"]).proposal
    )
    prepare_proposal(from_file, None, context)
    assert torch.equal(proposal_boxes(from_file, image), boxes)
    assert fingerprint(from_file)["weights"].startswith("file:") and fingerprint(trained)[
        "weights"
    ].startswith("trained:")
    assert fingerprint(from_file) != fingerprint(trained)
    assert isinstance(from_file._net, ObjectnessNet)


def test_eval_runs_lcdicd_with_proposal_detector(tiny_benchmark, tmp_path: Path, monkeypatch) -> None:
    from lcdicd_zoo.commands.eval import run as run_eval

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "run"
    cfg = compose("eval", [
        "data=synthetic_tiny", "methods=[lcdicd]", "proposal=detector", "feature=thumbnail", *TINY_NET,
        "eval.db_size=all", "eval.progress=false", "eval.n_overlays=0", "eval.field.enabled=false",
        "trainer.enable_progress_bar=false", f"output_dir={out}",
    ])  # fmt: skip
    run_eval(cfg)
    metrics = json.loads((out / "metrics.json").read_text())
    assert "lcdicd" in metrics["methods"]
    assert (tmp_path / "cache" / "models" / "proposal_net").is_dir()  # eval trained the missing model


# ------------------------------------------------------------ proposal_net from train pairs (1.3)


def _pairs_only(root: Path) -> dict:
    """The small 1.3 benchmark (conftest.add_train_pairs) with pair 2 (query 2, reference 1) given a
    disappeared change [5, 5, 4, 4] and a copy of pair 1's appeared box [2, 3, 10, 8]."""
    from conftest import add_train_pairs

    data = add_train_pairs(root, write_small_benchmark(root))
    data["train_pairs"][1]["changes"] = [
        {"id": 3, "category_id": 1, "bbox": [5, 5, 4, 4], "area": 16.0, "change": "disappeared"},
        {"id": 4, "category_id": 1, "bbox": [2, 3, 10, 8], "area": 80.0, "change": "appeared"},
    ]
    _write(root, data)
    return data


def test_pair_object_boxes_hand_worked(tmp_path: Path) -> None:
    """Pair 1 (query 1): appeared [2, 3, 10, 8] -> (2, 3, 12, 11) and changed [20, 10, 5, 5] ->
    (20, 10, 25, 15) are objects of image 1. Pair 2 (query 2, reference 1): its appeared box is an
    object of image 2; its disappeared [5, 5, 4, 4] -> (5, 5, 9, 9) one of its reference, image 1."""
    from lcdicd_zoo.models.proposal_net.trainable import box_source, pair_object_boxes

    root = tmp_path / "b"
    _pairs_only(root)
    bench = load_benchmark(root)
    assert box_source(bench) == "train_pairs"
    assert pair_object_boxes(bench) == {
        1: [(2.0, 3.0, 12.0, 11.0), (5.0, 5.0, 9.0, 9.0), (20.0, 10.0, 25.0, 15.0)],
        2: [(2.0, 3.0, 12.0, 11.0)],
    }


def test_box_source_prefers_object_boxes_and_refuses_neither(tmp_path: Path) -> None:
    from lcdicd_zoo.errors import UserError
    from lcdicd_zoo.models.proposal_net.trainable import box_source

    root = tmp_path / "b"
    data = _pairs_only(root)
    data["annotations"].append(
        {"id": 99, "image_id": 1, "category_id": 1, "bbox": [1, 2, 5, 4], "area": 20.0, "change": None}
    )
    _write(root, data)
    assert box_source(load_benchmark(root)) == "object_boxes"
    plain = tmp_path / "plain"
    write_small_benchmark(plain)
    with pytest.raises(UserError, match=r"no object boxes on train images .* and no train pairs \(1.3\)"):
        box_source(load_benchmark(plain))


def test_proposal_detector_runs_on_a_converted_folder_from_its_train_pairs(
    tmp_path: Path, monkeypatch, caplog
) -> None:
    """A converted ``pairs`` folder has no object boxes but train pairs: eval with proposal=detector
    trains proposal_net on their change boxes (the 12-px blob of pair c: 1 box on the 4 images of
    pairs c and d), says so in the log and the model's manifest, and scores lcdicd."""
    import logging

    from test_convert import convert, make_pairs

    from lcdicd_zoo.commands.eval import run as run_eval

    make_pairs(tmp_path / "src", train_pairs=True)
    bench, _ = convert("pairs", tmp_path / "src", tmp_path / "conv", "convert.min_area_px=2")
    assert not bench.object_annotations and len(bench.train_pairs) == 2
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "run"
    cfg = compose("eval", [
        "data=folder", f"data.root={tmp_path / 'conv'}", "methods=[lcdicd]", "proposal=detector",
        "feature=thumbnail", *TINY_NET, "eval.db_size=all", "eval.progress=false", "eval.n_overlays=0",
        "eval.field.enabled=false", "trainer.enable_progress_bar=false", f"output_dir={out}",
    ])  # fmt: skip
    with caplog.at_level(logging.INFO, logger="lcdicd_zoo.models.proposal_net.trainable"):
        run_eval(cfg)
    assert "proposal_net: learns from the train pairs' change boxes (1 boxes on 4 images)" in caplog.text
    (manifest,) = (tmp_path / "cache" / "models" / "proposal_net").glob("*/manifest.json")
    assert json.loads(manifest.read_text())["box_source"] == "train_pairs"
    assert "lcdicd" in json.loads((out / "metrics.json").read_text())["methods"]
