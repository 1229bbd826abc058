"""``feature=bow``: k-majority by hand, a seeded vocabulary, tf-idf by hand, the empty crop, the cache,
the batched path against a per-crop loop, and the commands (eval end to end, export refused)."""

from __future__ import annotations

import contextlib
import io
import json
import math
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.features import bow_vocabulary as V
from lcdicd_zoo.features.bow import BowFeature
from lcdicd_zoo.models.bow.trainable import BowVocabTrainable
from lcdicd_zoo.training import find_or_fit


def _trainable(**kw) -> BowVocabTrainable:
    args = {"name": "bow_vocab", "size": (128, 128), "words": 32, "detector": {"kind": "orb"}, **kw}
    return BowVocabTrainable(**args)


def test_k_majority_by_hand() -> None:
    """Bits p0 = 1100, p1 = 1110, p2 = 0011, p3 = 0001 from the centres p0, p2: Hamming distances put
    p0, p1 with p0 and p2, p3 with p2. Majority per bit (a tie is 0): cluster 0 sums (2, 2, 1, 0) of 2
    -> 1100; cluster 1 sums (0, 0, 1, 2) -> 0001. Next assignment: p2 = 0011 is 4 from 1100, 1 from
    0001 -> unchanged labels, stop. The mean (SIFT's update) of cluster 0 would be (1, 1, 0.5, 0)."""
    x = torch.tensor([[1, 1, 0, 0], [1, 1, 1, 0], [0, 0, 1, 1], [0, 0, 0, 1]], dtype=torch.float64)
    centres, iters = V.lloyd(x, x[[0, 2]], binary=True, max_iter=10)
    assert centres.tolist() == [[1, 1, 0, 0], [0, 0, 0, 1]] and iters == 1
    assert V.assign(x, centres).tolist() == [0, 0, 1, 1]
    assert V.sq_distances(x, centres).tolist() == [[0, 3], [1, 4], [4, 1], [3, 0]]  # = Hamming
    means, _ = V.lloyd(x, x[[0, 2]], binary=False, max_iter=1)
    assert means[0].tolist() == [1, 1, 0.5, 0]


def test_a_seed_fixes_the_vocabulary() -> None:
    """The same descriptors and seed give the same words (bits and floats); another seed other words."""
    g = torch.Generator().manual_seed(0)
    bits = (torch.rand(400, 256, generator=g) < 0.3).double()
    floats = torch.randint(0, 256, (400, 128), generator=g).double()
    for x, binary in ((bits, True), (floats, False)):
        a = V.fit_words(x, 16, seed=3, binary=binary, max_iter=30)
        assert torch.equal(a, V.fit_words(x, 16, seed=3, binary=binary, max_iter=30))
        assert not torch.equal(a, V.fit_words(x, 16, seed=4, binary=binary, max_iter=30))
        assert a.shape == (16, x.shape[1])
    assert set(V.fit_words(bits, 16, 3, True, 30).unique().tolist()) <= {0.0, 1.0}  # k-majority: binary
    with pytest.raises(ValueError, match="3 descriptors for a vocabulary of 16 words"):
        V.fit_words(bits[:3], 16, 0, True, 5)


def test_tfidf_by_hand() -> None:
    """Training documents (4) of 4 words: word 0 in docs 0, 1; word 1 in doc 0; word 2 in all; word 3
    in none -> idf = (ln 4/2, ln 4/1, ln 4/4, ln 4/1 (none counts as one)) = (ln 2, ln 4, 0, ln 4).
    Crop words (0, 0, 1): tf (2/3, 1/3, 0, 0) · idf = (2/3 ln 2, 2/3 ln 2, 0, 0) -> (1/√2, 1/√2, 0, 0).
    Crop (2): its only word has idf 0 -> zero vector; crop () -> zero vector; crop (3, 1): (½ ln 4,
    ½ ln 4) on words 3, 1 -> 1/√2 each."""
    docs = V.word_counts(torch.tensor([0, 1, 2, 0, 2, 2, 2]), torch.tensor([0, 0, 0, 1, 1, 2, 3]), 4, 4)
    idf = V.idf_weights(docs)
    assert torch.allclose(
        idf, torch.tensor([math.log(2), math.log(4), 0.0, math.log(4)], dtype=torch.float64)
    )
    counts = V.word_counts(torch.tensor([0, 0, 1, 2, 3, 1]), torch.tensor([0, 0, 0, 1, 3, 3]), 4, 4)
    v = V.tfidf(counts, idf)
    s = 1 / math.sqrt(2)
    want = torch.tensor([[s, s, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, s, 0, s]], dtype=torch.float64)
    assert torch.allclose(v, want)


def _fitted_feature(seed: int = 0) -> BowFeature:
    """A feature whose words are fitted on random-texture crops (no benchmark), with a given idf."""
    g = torch.Generator().manual_seed(seed)
    crops = torch.rand(6, 3, 128, 128, generator=g)
    feat = BowFeature(_trainable(words=16))
    x, _ = V.describe(crops, feat.vocabulary.detector)
    feat.centres = V.fit_words(x, 16, seed, True, 20).float()
    feat.idf = torch.linspace(0.5, 2.0, 16, dtype=torch.float64)  # given: noise crops hold every word (idf 0)
    return feat


def test_a_crop_without_keypoints_is_the_zero_vector() -> None:
    feat = _fitted_feature()
    crops = torch.cat([torch.full((1, 3, 128, 128), 0.5), torch.rand(1, 3, 128, 128)])
    v = feat(crops)
    assert v.shape == (2, 16) and v.dtype == torch.float32
    assert torch.equal(v[0], torch.zeros(16)) and torch.isclose(v[1].norm(), torch.tensor(1.0))


def test_the_batched_path_equals_a_loop_over_crops() -> None:
    """Per crop: ORB, each descriptor's nearest centre by popcount of XOR, counts, tf-idf, normalise."""
    feat = _fitted_feature()
    crops = torch.rand(4, 3, 128, 128)
    crops[2] = 0.3  # no keypoints
    got = feat(crops).double()
    orb = feat.vocabulary.detector.create()
    packed = np.packbits(feat.centres.numpy().astype(np.uint8), axis=1)
    for i, grey in enumerate(V.to_grey_uint8(crops)):
        _, d = orb.detectAndCompute(grey, None)
        counts = np.zeros(16)
        for row in d if d is not None else []:
            ham = [int(np.unpackbits(np.bitwise_xor(row, c)).sum()) for c in packed]
            counts[int(np.argmin(ham))] += 1
        v = counts / max(counts.sum(), 1) * feat.idf.numpy()
        v = v / np.linalg.norm(v) if np.linalg.norm(v) > 0 else v
        assert np.allclose(got[i].numpy(), v, atol=1e-6), i


def test_grey_conversion_is_opencvs() -> None:
    rgb = (torch.rand(1, 3, 5, 7) * 255).round() / 255
    want = cv2.cvtColor((rgb[0].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8), cv2.COLOR_RGB2GRAY)
    assert np.array_equal(V.to_grey_uint8(rgb)[0], want)


def test_vocabulary_is_cached_and_reused(tiny_benchmark, tmp_path: Path, monkeypatch) -> None:
    """The first prepare fits and publishes ``models/bow_vocab/<key>/``; a second finds it (fit not
    called); another vocabulary size is another entry; the fit is deterministic for the seed."""
    ctx = RunContext(cache_dir=str(tmp_path), seed=5, fit_or_load=find_or_fit)
    first = BowFeature(_trainable())
    first.prepare(tiny_benchmark, ctx)
    entries = sorted((tmp_path / "models" / "bow_vocab").glob("*/manifest.json"))
    assert len(entries) == 1 and json.loads(entries[0].read_text())["words"] == 32

    def refuse(*args, **kwargs):
        raise AssertionError("fitted again")

    monkeypatch.setattr(BowVocabTrainable, "fit", refuse)
    again = BowFeature(_trainable())
    again.prepare(tiny_benchmark, ctx)
    assert torch.equal(again.centres, first.centres) and again.fingerprint() == first.fingerprint()
    monkeypatch.undo()
    other = BowFeature(_trainable(words=16))
    other.prepare(tiny_benchmark, ctx)
    assert len(list((tmp_path / "models" / "bow_vocab").glob("*/manifest.json"))) == 2
    refit = BowFeature(_trainable())
    refit.prepare(
        tiny_benchmark, RunContext(cache_dir=str(tmp_path / "fresh"), seed=5, fit_or_load=find_or_fit)
    )
    assert torch.equal(refit.centres, first.centres) and torch.equal(refit.idf, first.idf)
    crops = torch.rand(3, 3, 128, 128)
    assert torch.equal(refit(crops), first(crops))


def _cli(args: list[str], cwd: Path, monkeypatch) -> tuple[int, str]:
    from lcdicd_zoo.cli import main

    monkeypatch.chdir(cwd)
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(cwd / "cache"))
    monkeypatch.setattr(sys, "argv", ["lcdicd_zoo"])
    out = io.StringIO()
    code = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        try:
            main(args)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
    return code, out.getvalue()


@pytest.mark.slow
def test_eval_with_feature_bow_end_to_end(tmp_path: Path, monkeypatch) -> None:
    args = ["eval", "data=synthetic_tiny", "eval.db_size=all", "methods=[lcdicd]", "feature=bow",
            "eval.progress=false", "eval.n_overlays=0", f"output_dir={tmp_path / 'out'}"]  # fmt: skip
    code, text = _cli(args, tmp_path, monkeypatch)
    assert code == 0, text[-3000:]
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert "lcdicd" in metrics["methods"]
    assert len(list((tmp_path / "cache" / "models" / "bow_vocab").glob("*/vocabulary.pt"))) == 1


def test_export_refuses_feature_bow_in_one_line(tmp_path: Path, monkeypatch) -> None:
    pytest.importorskip("onnxruntime", reason="the export extra (onnx, onnxruntime) is not installed")
    code, text = _cli(
        ["export", "data=synthetic_tiny", "feature=bow", f"out={tmp_path / 'onnx'}"], tmp_path, monkeypatch
    )
    lines = [ln for ln in text.splitlines() if ln.startswith("error: ")]
    assert code == 2 and "Traceback" not in text and len(lines) == 1, text[-3000:]
    assert "feature=bow cannot be exported" in lines[0] and "OpenCV" in lines[0]
    assert not (tmp_path / "onnx").exists() and not (tmp_path / "cache" / "models").exists()


def test_the_configs_build_the_feature() -> None:
    cfg = compose("eval", ["feature=bow", "bow_vocab.words=64", "bow_vocab.detector.kind=sift"])
    feat = instantiate(cfg.feature)
    assert isinstance(feat, BowFeature) and feat.dim == 64 and feat.input_size == (128, 128)
    assert feat.vocabulary.detector.dim == 128 and not feat.vocabulary.detector.binary
