"""Proposals (grid5, full, dense, gt, regions), their configs, and batch cropping on images that encode
coordinates."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

from lcdicd_zoo.proposals import (
    DenseProposals,
    FullImageProposals,
    Grid5Proposals,
    GTProposals,
    RegionProposals,
    crop_boxes,
    proposal_boxes,
    reads_ground_truth,
    reads_image,
)
from lcdicd_zoo.proposals.dense import window_offsets
from lcdicd_zoo.proposals.regions import contrast_scores
from lcdicd_zoo.store.keys import fingerprint

CONF = Path(__file__).resolve().parents[1] / "conf"


def coordinate_image(batch: int, height: int, width: int) -> torch.Tensor:
    """(B, 3, H, W): channel 0 = column u, channel 1 = row v, channel 2 = 100 * image index.

    Each channel is linear in the pixel centre, so any bilinear sample or bin average of it is the
    coordinate of the sample point (pixel u's value u sits at continuous x = u + 0.5)."""
    v, u = torch.meshgrid(torch.arange(height), torch.arange(width), indexing="ij")
    img = torch.stack([u, v, torch.zeros_like(u)]).float()
    out = img.unsqueeze(0).repeat(batch, 1, 1, 1)
    out[:, 2] = 100.0 * torch.arange(batch).float()[:, None, None]
    return out


def test_grid5_boxes_for_9x6_exactly() -> None:
    """w = 9, h = 6: w/3 = 3, 2w/3 = 6, h/3 = 2, 2h/3 = 4, so the six boxes are full, centre [3,6]x[2,4],
    top-left [0,6]x[0,4], top-right [3,9]x[0,4], bottom-left [0,6]x[2,6], bottom-right [3,9]x[2,6]."""
    boxes = Grid5Proposals()(9, 6)
    assert boxes.dtype == torch.get_default_dtype()
    assert boxes.tolist() == [
        [0, 0, 9, 6],
        [3, 2, 6, 4],
        [0, 0, 6, 4],
        [3, 0, 9, 4],
        [0, 2, 6, 6],
        [3, 2, 9, 6],
    ]
    assert Grid5Proposals.num_boxes == 6


def test_grid5_fractional_thirds_and_full() -> None:
    """w = 320: w/3 = 106.67 is kept fractional (no rounding to pixels; the membership rule decides)."""
    boxes = Grid5Proposals()(320, 240)
    assert boxes.shape == (6, 4)
    assert boxes[0].tolist() == [0, 0, 320, 240]
    assert boxes[1, 0].item() == pytest.approx(320 / 3)
    assert boxes[1, 2].item() == pytest.approx(640 / 3)
    full = FullImageProposals()
    assert full.num_boxes == 1 and full(320, 240).tolist() == [[0, 0, 320, 240]]


def test_fingerprint_is_the_config() -> None:
    """A proposal's cache fingerprint is its ``_target_`` and fields, as the YAML that built it says."""
    assert fingerprint(Grid5Proposals()) == {"_target_": "lcdicd_zoo.proposals.grid.Grid5Proposals"}
    assert fingerprint(FullImageProposals()) != fingerprint(Grid5Proposals())
    with pytest.raises(TypeError, match="not a dataclass instance"):
        fingerprint(object())


@pytest.mark.parametrize(("name", "cls"), [("grid5", Grid5Proposals), ("full", FullImageProposals)])
def test_yaml_instantiates(name: str, cls: type) -> None:
    obj = instantiate(OmegaConf.load(CONF / "proposal" / f"{name}.yaml"))
    assert isinstance(obj, cls)


def test_crop_at_native_size_is_an_exact_copy() -> None:
    """Box [2, 1, 6, 4] (4 wide, 3 high) to (3, 4): one sample per bin at the pixel centres, so the crop is
    pixels u = 2..5, v = 1..3 exactly: channel 0 rows [2, 3, 4, 5], channel 1 columns [1, 2, 3]."""
    img = coordinate_image(1, 6, 9)
    crop = crop_boxes(img, torch.tensor([[2.0, 1.0, 6.0, 4.0]]), (3, 4))
    assert crop.shape == (1, 3, 3, 4)
    assert torch.equal(crop[0], img[0, :, 1:4, 2:6])


def test_crop_downscale_is_area_average_and_batch_is_image_major() -> None:
    """Box [0, 0, 8, 6] to (3, 4): bins of 2x2 pixels, 2x2 samples each at the pixel centres, so output
    (y, x) = mean of pixels u in {2x, 2x+1}, v in {2y, 2y+1}: u-channel 2x + 0.5 = [0.5, 2.5, 4.5, 6.5],
    v-channel [0.5, 2.5, 4.5]. Two images x two boxes -> rows (img0 box0, img0 box1, img1 box0, img1 box1),
    told apart by channel 2 (0 or 100) and by box 1 = [2, 1, 6, 4] at native size."""
    img = coordinate_image(2, 6, 9)
    boxes = torch.tensor([[0.0, 0.0, 8.0, 6.0], [2.0, 1.0, 6.0, 4.0]])
    crops = crop_boxes(img, boxes, (3, 4))
    assert crops.shape == (4, 3, 3, 4)
    expected_u = torch.tensor([0.5, 2.5, 4.5, 6.5]).expand(3, 4)
    expected_v = torch.tensor([0.5, 2.5, 4.5])[:, None].expand(3, 4)
    for row in (0, 2):
        assert torch.allclose(crops[row, 0], expected_u)
        assert torch.allclose(crops[row, 1], expected_v)
    for row in (1, 3):
        assert torch.equal(crops[row, :2], img[0, :2, 1:4, 2:6])
    assert crops[:, 2].flatten(1).amax(1).tolist() == [0, 0, 100, 100]


def test_crop_subpixel_box_and_upscale_are_bilinear() -> None:
    """Box [1.5, 1, 5.5, 3] to (2, 4): sample x = 1.5 + bx + 0.5 = 2 + bx, the value at continuous x
    being x - 0.5 -> u-channel [1.5, 2.5, 3.5, 4.5]; v: 1 + by + 0.5 -> [1, 2].
    Upscale box [2, 2, 4, 4] to (4, 4): bins 0.5 px, 1 sample each at 2 + 0.25 + 0.5 bx -> values
    1.75 + 0.5 bx = [1.75, 2.25, 2.75, 3.25] in u (and the same in v, transposed)."""
    img = coordinate_image(1, 6, 9)
    crops = crop_boxes(img, torch.tensor([[1.5, 1.0, 5.5, 3.0]]), (2, 4))
    assert torch.allclose(crops[0, 0], torch.tensor([1.5, 2.5, 3.5, 4.5]).expand(2, 4))
    assert torch.allclose(crops[0, 1], torch.tensor([[1.0], [2.0]]).expand(2, 4))
    up = crop_boxes(img, torch.tensor([[2.0, 2.0, 4.0, 4.0]]), (4, 4))
    ramp = torch.tensor([1.75, 2.25, 2.75, 3.25])
    assert torch.allclose(up[0, 0], ramp.expand(4, 4))
    assert torch.allclose(up[0, 1], ramp[:, None].expand(4, 4))


def test_crop_per_image_boxes() -> None:
    """(B, n, 4) boxes: image 1 takes its own box; image index 1 shows in channel 2 (= 100)."""
    img = coordinate_image(2, 6, 9)
    boxes = torch.tensor([[[0.0, 0.0, 4.0, 3.0]], [[5.0, 3.0, 9.0, 6.0]]])
    crops = crop_boxes(img, boxes, (3, 4))
    assert torch.equal(crops[0], img[0, :, 0:3, 0:4])
    assert torch.equal(crops[1], img[1, :, 3:6, 5:9])
    with pytest.raises(ValueError, match="boxes must be"):
        crop_boxes(img, torch.zeros(3, 2, 4), (3, 4))


# --- variable part counts: dense, gt, regions (docs/architecture.md §6.1) ---------------------------

GRID5_12x6 = [[0, 0, 12, 6], [4, 2, 8, 4], [0, 0, 8, 4], [4, 0, 12, 4], [0, 2, 8, 6], [4, 2, 12, 6]]


def test_dense_windows_for_12x6_exactly() -> None:
    """Size 0.5, stride 0.25 on 12 x 6: windows 6 x 3, corners at fractions 0, .25, .5 of each side
    (0.5 + 0.5 = 1 is the last that fits): x0 in {0, 3, 6}, y0 in {0, 1.5, 3}, row-major after grid5's
    six (w/3 = 4, h/3 = 2)."""
    boxes = DenseProposals(sizes=(0.5,), strides=(0.25,))(12, 6)
    windows = [[x, y, x + 6, y + 3] for y in (0, 1.5, 3) for x in (0, 3, 6)]
    assert boxes.tolist() == GRID5_12x6 + windows
    assert DenseProposals.reads_image is False
    assert torch.equal(
        proposal_boxes(DenseProposals(sizes=(0.5,), strides=(0.25,)), torch.zeros(3, 6, 12)), boxes
    )


def test_dense_offsets_count_despite_float_rounding_and_default_count() -> None:
    """(1 - 0.3) / 0.1 = 6.9999999999999991 in floats: still 8 corners 0, .1, ..., .7. The defaults
    (0.25 by 0.125: 7 x 7; 0.5 by 0.25: 3 x 3) give 6 + 49 + 9 = 64 boxes."""
    assert len(window_offsets(0.3, 0.1)) == 8
    assert window_offsets(0.5, 0.3) == [0.0, 0.3]  # 0.6 + 0.5 > 1
    assert DenseProposals()(320, 240).shape == (64, 4)
    with pytest.raises(ValueError, match="one stride per size"):
        DenseProposals(sizes=(0.5,), strides=(0.25, 0.5))


class _Ann:
    def __init__(self, bbox: list[float]) -> None:
        self.bbox = bbox


def test_gt_boxes_are_grid5_then_annotations() -> None:
    """COCO [x, y, w, h] = [1, 2, 3, 1.5] -> XYXY [1, 2, 4, 3.5]; none -> grid5 alone."""
    gt = GTProposals()
    image = torch.zeros(3, 6, 12)
    got = gt.boxes(image, [_Ann([1, 2, 3, 1.5]), _Ann([8, 0, 4, 6])])
    assert got.tolist() == GRID5_12x6 + [[1, 2, 4, 3.5], [8, 0, 12, 6]]
    assert gt.boxes(image).tolist() == GRID5_12x6 == proposal_boxes(gt, image, []).tolist()
    assert reads_ground_truth(gt) and reads_image(gt) and not reads_ground_truth(Grid5Proposals())


def _two_rectangles() -> torch.Tensor:
    """64 x 48 grey 128 with a bright rectangle A = [8, 24) x [6, 20) (230) and a dark B = [36, 56) x
    [24, 40) (20)."""
    img = torch.full((3, 48, 64), 128 / 255)
    img[:, 6:20, 8:24] = 230 / 255
    img[:, 24:40, 36:56] = 20 / 255
    return img


def test_regions_find_the_rectangles_exactly() -> None:
    """MSER finds A and B as regions whose boxes are exactly their pixel extents. Contrast (ring = 0.5):
    A's ring [0, 32) x [0, 27) and B's [26, 64) x [16, 48) hold only background, so the scores are
    |230 - 128| / 255 * sqrt(3) = 0.6928 and |20 - 128| / 255 * sqrt(3) = 0.7336: B first."""
    prop = RegionProposals()
    boxes, scores = prop.scored(_two_rectangles())
    assert boxes.tolist() == [[36, 24, 56, 40], [8, 6, 24, 20]]
    assert scores.tolist() == pytest.approx([108 / 255 * 3**0.5, 102 / 255 * 3**0.5])
    full = prop.boxes(_two_rectangles())
    assert full[:6].tolist() == Grid5Proposals()(64, 48).tolist()
    assert full[6:].tolist() == [[36, 24, 56, 40], [8, 6, 24, 20]]
    assert RegionProposals(top_k=1).boxes(_two_rectangles())[6:].tolist() == [[36, 24, 56, 40]]
    assert RegionProposals(max_area=0.08).scored(_two_rectangles())[0].tolist() == [
        [8, 6, 24, 20]
    ]  # B: 0.104


def test_regions_nms_and_contrast_against_a_naive_loop() -> None:
    """A box and a copy shifted by one pixel (IoU 0.88) keep one after NMS at 0.5; the contrast of
    every box equals a per-box loop over the pixels of the box and of its ring."""
    img = torch.rand(3, 20, 30, generator=torch.Generator().manual_seed(0))
    boxes = torch.tensor([[2, 3, 10, 12], [3, 3, 11, 12], [0, 0, 30, 20], [20, 5, 29, 19]])
    got = contrast_scores(img, boxes, 0.5)
    for k, (x0, y0, x1, y1) in enumerate(boxes.tolist()):
        gx, gy = (x1 - x0) * 0.5, (y1 - y0) * 0.5
        ox0, oy0 = max(0, round(x0 - gx)), max(0, round(y0 - gy))
        ox1, oy1 = min(30, round(x1 + gx)), min(20, round(y1 + gy))
        ring = torch.zeros(20, 30, dtype=torch.bool)
        ring[oy0:oy1, ox0:ox1] = True
        ring[y0:y1, x0:x1] = False
        if not ring.any():
            assert got[k] == 0
            continue
        inside = img[:, y0:y1, x0:x1].double().mean(dim=(1, 2))
        around = img.double()[:, ring].mean(dim=1)
        assert got[k].item() == pytest.approx((inside - around).norm().item(), abs=1e-9)
    from torchvision.ops import nms

    assert nms(boxes[:2].double(), torch.tensor([0.9, 0.8], dtype=torch.float64), 0.5).tolist() == [0]


def test_plain_size_callables_still_work() -> None:
    """A user's own ``(width, height)`` callable is called with the image's size."""
    assert proposal_boxes(lambda w, h: torch.tensor([[0.0, 0.0, w, h]]), torch.zeros(3, 4, 5)).tolist() == [
        [0, 0, 5, 4]
    ]


@pytest.mark.parametrize(
    ("name", "cls"), [("dense", DenseProposals), ("gt", GTProposals), ("regions", RegionProposals)]
)
def test_new_yaml_instantiates_and_fingerprints_as_json(name: str, cls: type) -> None:
    """Hydra hands lists as ListConfig: the fingerprint (the cache key) must still be plain JSON."""
    import json

    obj = instantiate(OmegaConf.load(CONF / "proposal" / f"{name}.yaml"))
    assert isinstance(obj, cls)
    fp = json.loads(json.dumps(fingerprint(obj)))
    assert fp["_target_"].endswith(cls.__name__)
    if name == "dense":
        assert fp["sizes"] == [0.25, 0.5] and fp["strides"] == [0.125, 0.25]
