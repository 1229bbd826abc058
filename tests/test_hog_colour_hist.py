"""``feature=hog`` and ``feature=colour_hist``: hand-worked values and naive per-pixel references."""

from __future__ import annotations

import colorsys
import math

import numpy as np
import pytest
import torch

from lcdicd_zoo.features.colour_hist import ColourHistogram, rgb_to_hsv
from lcdicd_zoo.features.hog import HOGFeature


def _grey(rows: list[list[float]]) -> torch.Tensor:
    x = torch.tensor(rows, dtype=torch.float32)
    return x.expand(1, 3, *x.shape).clone()


def test_hog_of_a_step_edge_by_hand() -> None:
    """4 x 4 crop, columns (0, 0, 1, 3) in every row; cell 2, block 2 (one block), 9 bins of 20°.

    gx = x[c+1] - x[c-1]: column 1 gets 1 - 0 = 1, column 2 gets 3 - 0 = 3, border columns 0; gy = 0.
    So θ = 0° (bin 0) and each cell's bin 0 is the mean magnitude over its 4 pixels: left cells
    (2 · 1) / 4 = 0.5, right cells (2 · 3) / 4 = 1.5. Block (0.5, 1.5, 0.5, 1.5) / √5 =
    (0.2236, 0.6708, ...), clipped at 0.2 -> all 0.2, renormalised -> 0.5 each (plain L2 would keep
    0.2236 / 0.6708). With linear votes θ = 0 sits half-way between the centres of bins 8 (170°) and
    0 (10°): each gets half, i.e. 0.25 / 0.75 per cell; / √2.5 -> 0.1581 / 0.4743; clip -> 0.1581 / 0.2;
    renormalised by √(4 · 0.1581² + 4 · 0.2²) = 0.5099 -> 0.3101 / 0.3922.
    """
    crop = _grey([[0, 0, 1, 3]] * 4)
    hog = HOGFeature(size=(4, 4), cell=2, block=2, bins=9, normalize=False)
    v = hog(crop).reshape(4, 9)  # cells (0,0), (0,1), (1,0), (1,1)
    want = torch.zeros(4, 9)
    want[:, 0] = 0.5
    assert hog.dim == 36 and torch.allclose(v, want, atol=1e-6)
    lin = HOGFeature(size=(4, 4), cell=2, block=2, bins=9, interpolation="linear", normalize=False)
    v = lin(crop).reshape(4, 9)
    want = torch.zeros(4, 9)
    want[0, [0, 8]] = want[2, [0, 8]] = 0.25 / math.sqrt(2.5) / math.sqrt(4 * 0.025 + 4 * 0.04)
    want[1, [0, 8]] = want[3, [0, 8]] = 0.2 / math.sqrt(4 * 0.025 + 4 * 0.04)
    assert torch.allclose(v, want, atol=1e-5), v
    assert torch.allclose(want[0, 0], torch.tensor(0.3101), atol=1e-4)
    assert torch.allclose(HOGFeature(size=(4, 4), cell=2, block=2)(crop).norm(), torch.tensor(1.0))


def _naive_hog(img: np.ndarray, cell: int, block: int, bins: int, signed: bool, linear: bool) -> np.ndarray:
    """skimage's HOG written out per pixel, per cell, per block (float64): (3, h, w) in, the vector out."""
    c, h, w = img.shape
    gy, gx = np.zeros_like(img), np.zeros_like(img)
    gx[:, :, 1:-1] = img[:, :, 2:] - img[:, :, :-2]
    gy[:, 1:-1, :] = img[:, 2:, :] - img[:, :-2, :]
    span = 360.0 if signed else 180.0
    width = span / bins
    ncy, ncx = h // cell, w // cell
    cells = np.zeros((ncy, ncx, bins))
    for y in range(ncy * cell):
        for x in range(ncx * cell):
            mags = [math.hypot(gx[k, y, x], gy[k, y, x]) for k in range(c)]
            k = int(np.argmax(mags))
            theta = math.degrees(math.atan2(gy[k, y, x], gx[k, y, x])) % span
            if linear:
                t = theta / width - 0.5
                lo = math.floor(t)
                cells[y // cell, x // cell, lo % bins] += mags[k] * (1 - (t - lo)) / cell**2
                cells[y // cell, x // cell, (lo + 1) % bins] += mags[k] * (t - lo) / cell**2
            else:
                cells[y // cell, x // cell, min(int(theta // width), bins - 1)] += mags[k] / cell**2
    out = []
    for by in range(ncy - block + 1):
        for bx in range(ncx - block + 1):
            v = cells[by : by + block, bx : bx + block].ravel()
            v = v / math.sqrt((v**2).sum() + 1e-10)
            v = np.minimum(v, 0.2)
            out.append(v / math.sqrt((v**2).sum() + 1e-10))
    return np.concatenate(out)


@pytest.mark.parametrize(("signed", "linear"), [(False, False), (True, False), (False, True)])
def test_hog_equals_the_naive_loop(signed: bool, linear: bool) -> None:
    torch.manual_seed(0)
    crops = torch.rand(3, 3, 20, 28)
    hog = HOGFeature(size=(20, 28), cell=4, block=3, bins=7, signed=signed,
                     interpolation="linear" if linear else "hard", normalize=False)  # fmt: skip
    got = hog(crops)
    assert got.shape == (3, hog.dim) and hog.dim == 3 * 5 * 9 * 7
    for i in range(3):
        want = _naive_hog(crops[i].double().numpy(), 4, 3, 7, signed, linear)
        assert np.allclose(got[i].numpy(), want, atol=1e-5)


def test_hog_grey_and_fingerprint() -> None:
    """grey: the luminance's gradients; a colour crop whose channels are equal gives the same HOG."""
    crop = _grey([[0, 0, 1, 3]] * 4)
    assert torch.allclose(
        HOGFeature(size=(4, 4), cell=2, grey=True)(crop), HOGFeature(size=(4, 4), cell=2)(crop)
    )
    assert HOGFeature().fingerprint()["name"] == "hog" and HOGFeature().dim == 7 * 7 * 4 * 9
    with pytest.raises(ValueError, match="fewer than one block"):
        HOGFeature(size=(8, 8), cell=8, block=2)


def test_rgb_to_hsv_is_colorsys() -> None:
    torch.manual_seed(1)
    x = torch.rand(2, 3, 5, 4)
    x[0, :, 0, 0] = torch.tensor([0.5, 0.5, 0.5])  # grey: hue and saturation 0
    x[0, :, 0, 1] = 0.0  # black
    x[0, :, 0, 2] = torch.tensor([0.2, 0.7, 0.7])  # G and B tie for the maximum
    got = rgb_to_hsv(x)
    for b in range(2):
        for i in range(5):
            for j in range(4):
                want = colorsys.rgb_to_hsv(*x[b, :, i, j].tolist())
                assert np.allclose(got[b, :, i, j].numpy(), want, atol=1e-6)


def test_colour_histogram_by_hand() -> None:
    """Two pixels, red (1, 0, 0) and cyan (0, 1, 1): HSV (0, 1, 1) and (0.5, 1, 1).

    joint, hard, bins (2, 2, 2): red -> (0, 1, 1) = index 0·4 + 1·2 + 1 = 3; cyan -> (1, 1, 1) = 7.
    L1: 0.5 at 3 and 7; L2: 1/√2 there.
    per_channel, soft, bins (4, 1, 1): hue centres 0.125, 0.375, 0.625, 0.875; hue 0 is half-way
    between the last and the first (it wraps): 0.5 / 0.5; hue 0.5 between bins 1 and 2: 0.5 / 0.5.
    So the hue histogram is (0.5, 0.5, 0.5, 0.5); S and V one bin each, 2 votes; L1 over the whole
    concatenation (total 6): (1/12, 1/12, 1/12, 1/12, 1/3, 1/3).
    """
    crop = torch.tensor([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]).reshape(1, 3, 1, 2)
    l1 = ColourHistogram(size=(1, 2), bins=(2, 2, 2), binning="hard", norm="l1")
    want = torch.zeros(1, 8)
    want[0, [3, 7]] = 0.5
    assert l1.dim == 8 and torch.allclose(l1(crop), want)
    l2 = ColourHistogram(size=(1, 2), bins=(2, 2, 2), binning="hard", norm="l2")
    assert torch.allclose(l2(crop), want * math.sqrt(2))
    soft = ColourHistogram(size=(1, 2), bins=(4, 1, 1), mode="per_channel", binning="soft", norm="l1")
    assert soft.dim == 6
    assert torch.allclose(soft(crop), torch.tensor([[1 / 12] * 4 + [1 / 3] * 2]))


def _naive_hist(
    img: np.ndarray, bins: tuple[int, int, int], soft: bool, circular: tuple[bool, ...]
) -> np.ndarray:
    """Per pixel, per channel weights, joint by nested loops; L1-normalised."""
    hist = np.zeros(bins)
    for p in img.reshape(3, -1).T:
        ws = []
        for c, n in enumerate(bins):
            w = np.zeros(n)
            if not soft:
                w[min(int(p[c] * n), n - 1)] = 1
            else:
                t = p[c] * n - 0.5
                if not circular[c]:
                    t = min(max(t, 0), n - 1)
                lo = math.floor(t)
                w[lo % n] += 1 - (t - lo)
                w[(lo + 1) % n if circular[c] else min(lo + 1, n - 1)] += t - lo
            ws.append(w)
        hist += np.einsum("i,j,k->ijk", *ws)
    return hist.ravel() / hist.sum()


@pytest.mark.parametrize("space", ["hsv", "opponent", "rgb"])
@pytest.mark.parametrize("binning", ["hard", "soft"])
def test_colour_histogram_equals_the_naive_loop(space: str, binning: str) -> None:
    torch.manual_seed(2)
    crops = torch.rand(2, 3, 6, 5)
    feat = ColourHistogram(size=(6, 5), space=space, bins=(5, 3, 4), binning=binning, norm="l1")
    got = feat(crops)
    for b in range(2):
        chans = feat.channels(crops[b : b + 1])[0].double().numpy()
        want = _naive_hist(chans, (5, 3, 4), binning == "soft", (space == "hsv", False, False))
        assert np.allclose(got[b].numpy(), want, atol=1e-6)
    per = ColourHistogram(
        size=(6, 5), space=space, bins=(5, 3, 4), mode="per_channel", binning=binning, norm="l1"
    )
    joint = got.reshape(2, 5, 3, 4)
    marginals = torch.cat([joint.sum((2, 3)), joint.sum((1, 3)), joint.sum((1, 2))], 1) / 3
    assert torch.allclose(per(crops), marginals, atol=1e-6)  # per channel = the joint's marginals
