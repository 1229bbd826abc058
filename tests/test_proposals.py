"""Grid proposals, their registry and configs, and batch cropping on images that encode coordinates."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

from lcdicd_zoo.configs import fingerprint
from lcdicd_zoo.proposals import FullImageProposals, Grid5Proposals, crop_boxes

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
