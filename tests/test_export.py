"""ONNX export: the wrappers do exactly what eval does (torch only, always run), and the export command
writes graphs whose onnxruntime outputs match torch on real benchmark images (needs onnxruntime)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.export.wrappers import AreaResize, FeatureGraph, ReconstructionErrorGraph, area_matrix
from lcdicd_zoo.models.ae_baseline.torch_model import ClusteredAutoencoders
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder
from lcdicd_zoo.models.generic_ae.trainable import NormalizedEncoder
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.map_index import encode_batch


def test_area_matrix_by_hand() -> None:
    """3 -> 2: output 0 averages inputs [0, 2) = floor(0*3/2)..ceil(1*3/2), output 1 inputs [1, 3)."""
    assert area_matrix(3, 2).tolist() == [[0.5, 0.5, 0.0], [0.0, 0.5, 0.5]]
    assert area_matrix(2, 4).tolist() == [[1, 0], [1, 0], [0, 1], [0, 1]]  # upscaling repeats


def test_area_resize_equals_torch_area_interpolation() -> None:
    x = torch.rand(1, 3, 72, 96)
    for size in ((32, 32), (128, 128), (24, 40)):
        torch.testing.assert_close(AreaResize((72, 96), size)(x), F.interpolate(x, size=size, mode="area"))


def test_the_graphs_compute_what_eval_computes() -> None:
    """FeatureGraph(uint8 image, boxes) == the map index's encode_batch with feature=generic_ae's encoder;
    ReconstructionErrorGraph(uint8 image) == the AE baseline's ClusteredAutoencoders.loc."""
    torch.manual_seed(0)
    net = ConvAutoencoder(channels=[8, 8], input_size=[32, 32]).eval()
    image = np.random.default_rng(0).integers(0, 256, (72, 96, 3), dtype=np.uint8)
    boxes = Grid5Proposals()(96, 72)
    encoder = NormalizedEncoder(net)

    class Feature(torch.nn.Module):  # what GenericAEFeature.forward computes
        input_size = (32, 32)

        def forward(self, crops):
            return net.encode(crops, normalize=True)

    want = encode_batch(to_tensor(image)[None], Grid5Proposals(), Feature())[0]
    with torch.no_grad():
        got = FeatureGraph(encoder, (32, 32))(torch.from_numpy(image), boxes)
        torch.testing.assert_close(got, want)
        aes = ClusteredAutoencoders([net]).eval()
        loc = ReconstructionErrorGraph(net, (32, 32), (72, 96))(torch.from_numpy(image))
    torch.testing.assert_close(loc, aes.loc(to_tensor(image), 0), atol=1e-5, rtol=1e-4)


GENERIC = [
    "generic_ae.max_epochs=1",
    "generic_ae.module.net.channels=[8,8]",
    "generic_ae.module.net.input_size=[32,32]",
]
BASELINE = ["ae_baseline.k=2", "ae_baseline.kmeans.n_init=1",
            "ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=1", "ae_baseline.init=scratch",
            "ae_baseline.module.net.channels=[8,8]", "ae_baseline.module.net.input_size=[32,32]"]  # fmt: skip
PLACE_NET = ["place_net.max_epochs=1", "place_net.batch_classes=4", "place_net.module.net.channels=[8,16]",
             "place_net.module.net.input_size=[32,32]", "place_net.module.net.dim=16"]  # fmt: skip
RUN = ["data=synthetic_tiny", "trainer.enable_progress_bar=false", "export.n_samples=4", *GENERIC]


@pytest.mark.parametrize(
    ("choice", "files"),
    [
        ("model=generic_ae", ["generic_ae_feature.onnx"]),
        ("model=ae_baseline", ["ae_baseline_all_00.onnx", "ae_baseline_all_01.onnx"]),
        ("model=place_net", ["place_net_feature.onnx"]),
        ("feature=place_net", ["feature_place_net.onnx"]),
        ("model=fc_siam_diff", ["fc_siam_diff_pair.onnx"]),
        ("model=siam_resnet", ["siam_resnet_pair.onnx"]),
        ("feature=thumbnail", ["feature_thumbnail.onnx"]),
        ("feature=hog", ["feature_hog.onnx"]),
        ("feature=colour_hist", ["feature_colour_hist.onnx"]),
        ("feature=torchvision", ["feature_torchvision.onnx"]),
    ],
)
def test_export_command_writes_checked_graphs(
    choice: str, files: list[str], tmp_path: Path, monkeypatch
) -> None:
    pytest.importorskip("onnxruntime", reason="the export extra (onnx, onnxruntime) is not installed")
    import onnxruntime as ort
    from hydra.core.hydra_config import HydraConfig

    from lcdicd_zoo.commands.export import run

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "onnx"
    extra = {
        "model=ae_baseline": BASELINE,
        "model=place_net": PLACE_NET,
        "feature=place_net": PLACE_NET,
        "model=fc_siam_diff": ["fc_siam_diff.max_epochs=1", "fc_siam_diff.input_size=[32,48]"],
        "model=siam_resnet": ["siam_resnet.max_epochs=1", "siam_resnet.input_size=[32,48]"],
        "feature=torchvision": [
            "feature.weights=random",
            "feature.layer=last",
            "feature.size=[64,64]",
        ],  # GeM
    }.get(choice, [])
    cfg = compose("export", [*RUN, choice, *extra, f"out={out}", f"output_dir={tmp_path / 'run'}"],
                  return_hydra_config=True)  # fmt: skip
    HydraConfig().set_config(cfg)
    manifest = run(cfg)
    assert sorted(p.name for p in out.iterdir()) == sorted([*files, "manifest.json"])
    assert json.loads((out / "manifest.json").read_text()) == json.loads(json.dumps(manifest, default=str))
    for record in manifest["graphs"]:
        parity = record["parity"]
        assert parity["passed"] and parity["samples"] == 4 and parity["atol"] == 1e-4
        assert max(parity["max_abs_diff"].values()) < 1e-5, parity
    if choice == "model=generic_ae":  # the file's own run on a crop, against the cached model's feature
        from lcdicd_zoo.data.format_v1 import load_benchmark

        (record,) = manifest["graphs"]
        assert [i["name"] for i in record["inputs"]] == ["image", "boxes"]
        assert record["inputs"][0]["dtype"] == "uint8" and record["inputs"][0]["shape"] == [
            "height",
            "width",
            3,
        ]
        bench = load_benchmark(manifest["benchmark"]["root"])
        qid = manifest["benchmark"]["sample_image_ids"][0]
        image = bench.load_image(qid)
        feature = instantiate(compose("eval", ["data=synthetic_tiny", *GENERIC]).feature)
        from lcdicd_zoo.configs import to_plain
        from lcdicd_zoo.context import RunContext
        from lcdicd_zoo.training import find_or_fit

        ctx = RunContext(
            cache_dir=str(tmp_path / "cache"),
            train_missing=False,
            trainer=to_plain(cfg.trainer),
            fit_or_load=find_or_fit,
        )
        feature.prepare(bench, ctx)  # the model export used: found in the cache, not trained again
        want = encode_batch(to_tensor(image)[None], Grid5Proposals(), feature)[0].numpy()
        session = ort.InferenceSession(str(out / record["file"]), providers=["CPUExecutionProvider"])
        (got,) = session.run(None, {"image": image, "boxes": Grid5Proposals()(*image.shape[1::-1]).numpy()})
        assert np.abs(got - want).max() < 1e-5


def test_export_with_detector_boxes_trains_proposal_net_first(tmp_path: Path, monkeypatch) -> None:
    """``export proposal=detector`` composes ``proposal_net`` and prepares the detector before it picks
    the parity samples (it failed on a missing ``${proposal_net}`` before), so the samples' boxes are
    grid5's six plus the detector's, and the network lands in the cache."""
    pytest.importorskip("onnxruntime", reason="the export extra (onnx, onnxruntime) is not installed")
    from hydra.core.hydra_config import HydraConfig

    from lcdicd_zoo.commands.export import run

    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "onnx"
    tiny_net = ["proposal_net.max_epochs=1", "proposal_net.batch_size=4",
                "proposal_net.module.net.channels=[8,8]", "proposal_net.module.net.head_channels=8",
                "proposal_net.module.net.input_size=[32,48]"]  # fmt: skip
    cfg = compose("export", [*RUN, "feature=hog", "proposal=detector", *tiny_net, f"out={out}",
                             f"output_dir={tmp_path / 'run'}"], return_hydra_config=True)  # fmt: skip
    HydraConfig().set_config(cfg)
    manifest = run(cfg)
    (record,) = manifest["graphs"]
    assert record["parity"]["passed"] and record["parity"]["samples"] == 4
    assert len(list((tmp_path / "cache" / "models" / "proposal_net").glob("*/manifest.json"))) == 1
