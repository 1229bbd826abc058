"""Property-based tests of two inputs users hand the package directly: the online API's frames and the
converters' change masks (issue 23). Example counts are small: the whole file runs in seconds.

- Frames: any array or tensor (dtype, 0 to 4 axes of 0 to 6) is either converted by
  :func:`lcdicd_zoo.online.as_frame` to exactly what a numpy reference computes, or refused with its
  one-line :class:`FrameError`; never another exception. A few random valid frames go through
  ``SLAMMap.query`` on a small map and give a LoC map of the frame's size.
- Masks: a random mask image (grey 8 / 16 bit, palette, grey RGB, colour RGB, a size that may differ
  from t1's) converted by ``convert pairs`` under each mask rule either gives annotations whose masks'
  union is exactly the rule applied to the decoded values, or a :class:`ConvertError`.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image

from lcdicd_zoo.data.convert import BenchmarkBuilder, ConvertError
from lcdicd_zoo.data.convert.pairs import PairsConverter
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.data.masks import segmentation_mask
from lcdicd_zoo.online import FrameError, SLAMMap, as_frame

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CH = (1, 3, 4)
SCALE = {np.dtype(np.uint8): 255.0, np.dtype(np.uint16): 65535.0}

DTYPES = st.sampled_from([np.uint8, np.uint16, np.int16, np.int64, np.float32, np.float64, np.bool_])


@st.composite
def arrays(draw: st.DrawFn) -> np.ndarray:
    dtype = np.dtype(draw(DTYPES))
    shape = tuple(draw(st.lists(st.integers(0, 6), min_size=0, max_size=4)))
    if dtype.kind == "f":
        elements = st.floats(-0.5, 1.5, width=dtype.itemsize * 8) | st.sampled_from([0.0, 1.0, np.nan])
        return draw(hnp.arrays(dtype, shape, elements=elements))
    return draw(hnp.arrays(dtype, shape))


def reference(a: np.ndarray) -> torch.Tensor | None:
    """The frame rules in numpy, or None where the frame is refused."""
    if a.dtype not in SCALE and a.dtype.kind != "f" or a.ndim not in (2, 3) or a.size == 0:
        return None
    if a.ndim == 2:
        a = a[..., None]
    elif (a.shape[0] in CH) == (a.shape[-1] in CH):
        return None  # ambiguous, or no channel axis
    elif a.shape[0] in CH:
        a = np.moveaxis(a, 0, -1)
    x = a.astype(np.float64) / SCALE.get(a.dtype, 1.0)
    if not np.isfinite(x).all() or x.min() < 0 or x.max() > 1:
        return None
    rgb = np.repeat(x, 3, axis=-1) if x.shape[-1] == 1 else x[..., :3]
    return torch.from_numpy(rgb.astype(np.float32)).permute(2, 0, 1)


@FAST
@given(arrays(), st.booleans())
def test_any_frame_is_converted_exactly_or_refused_by_name(a: np.ndarray, as_tensor: bool) -> None:
    frame = torch.from_numpy(a) if as_tensor and a.dtype != np.uint16 else a
    want = reference(a)
    if want is None:
        with pytest.raises(FrameError) as err:
            as_frame(frame)
        assert str(err.value).startswith("frame: ") and "\n" not in str(err.value)
        return
    got = as_frame(frame)
    assert got.dtype == torch.float32 and got.shape == want.shape
    assert torch.allclose(got, want, rtol=0, atol=1e-6)


@pytest.fixture(scope="module")
def small_map() -> SLAMMap:
    slam = SLAMMap.from_config(["data=synthetic_tiny", "feature=thumbnail"])
    slam.detector.index.database = None
    for rec in slam.benchmark.images[:3]:
        slam.add(slam.benchmark.load_image(rec.id))
    return slam


@SLOW
@given(
    st.integers(5, 24),
    st.integers(5, 24),
    st.sampled_from(["hwc", "chw", "grey", "rgba"]),
    st.integers(0, 2**32 - 1),
)
def test_random_valid_frames_query_the_map(
    small_map: SLAMMap, h: int, w: int, layout: str, seed: int
) -> None:
    """A frame of any valid layout and size from 2 x 5 up gives a LoC map of its size and 3 hypotheses."""
    rng = np.random.default_rng(seed)
    channels = {"hwc": 3, "chw": 3, "grey": 1, "rgba": 4}[layout]
    a = rng.integers(0, 256, (h, w, channels), dtype=np.uint8)
    frame = {"hwc": a, "chw": a.transpose(2, 0, 1), "grey": a[..., 0], "rgba": a}[layout]
    result = small_map.query(frame, k=3)
    assert result.loc.shape == (h, w) and result.hypotheses.numel() == 3


# ------------------------------------------------------------------------------------------- masks

H, W = 12, 16


@st.composite
def masks(draw: st.DrawFn) -> tuple[Image.Image, np.ndarray | None]:
    """A mask image and its decoded label values (None: a colour mask, which the reader refuses)."""
    kind = draw(st.sampled_from(["L", "I;16", "P", "grey RGB", "colour RGB"]))
    h = draw(st.sampled_from([H, H, H, H - 1]))  # now and then a size that does not match t1
    values = st.integers(0, 65535 if kind == "I;16" else 255)
    labels = draw(hnp.arrays(np.int64, (h, W), elements=values))
    if kind == "L":
        return Image.fromarray(labels.astype(np.uint8), mode="L"), labels
    if kind == "I;16":
        return Image.fromarray(labels.astype(np.uint16)), labels
    if kind == "P":
        im = Image.fromarray(labels.astype(np.uint8), mode="P")
        im.putpalette([c for i in range(256) for c in (i, 255 - i, (7 * i) % 256)])
        return im, labels
    rgb = np.repeat(labels[..., None], 3, axis=-1).astype(np.uint8)
    if kind == "colour RGB":
        rgb[0, 0] = (10, 20, 30)
        return Image.fromarray(rgb, mode="RGB"), None
    return Image.fromarray(rgb, mode="RGB"), labels


RULES = {"nonzero": lambda v: v > 0, "white": lambda v: v >= 128, "black": lambda v: v < 128}


@FAST
@given(masks(), st.sampled_from(sorted(RULES)))
def test_any_mask_converts_exactly_or_is_refused_by_path(mask: tuple, rule: str) -> None:
    image, labels = mask
    with tempfile.TemporaryDirectory() as tmp:
        src, out = Path(tmp) / "src", Path(tmp) / "out"
        for folder in ("t0", "t1", "mask"):
            (src / folder).mkdir(parents=True)
        rng = np.random.default_rng(0)
        for folder in ("t0", "t1"):
            cv2.imwrite(str(src / folder / "a.png"), rng.integers(0, 256, (H, W, 3), dtype=np.uint8))
        image.save(src / "mask" / "a.png")
        builder = BenchmarkBuilder(out)
        try:
            PairsConverter(mask_rule=rule).convert(src, builder)
            builder.finish({"name": "fuzz"})
        except ConvertError as exc:
            assert "\n" not in str(exc) and str(src / "mask" / "a.png") in str(exc)
            assert labels is None or labels.shape != (H, W), str(exc)  # refused: colour or size only
            return
        assert labels is not None and labels.shape == (H, W)
        bench = load_benchmark(out)
        query = bench.by_role("query")[0]
        union = np.zeros((H, W), bool)
        for ann in bench.annotations_of(query.id):
            union |= segmentation_mask(ann.segmentation, H, W).astype(bool)
        assert np.array_equal(union, RULES[rule](labels))
