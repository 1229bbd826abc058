"""The differencing maths (architecture §6.8): hand-worked values and naive per-pixel references."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from lcdicd_zoo.models.differencing.filters import gaussian_kernel1d, masked_blur, normalize_colours
from lcdicd_zoo.models.differencing.pca_kmeans import pca_kmeans_score
from lcdicd_zoo.models.differencing.pixel import change_magnitude, cva_score, otsu_threshold, pixel_difference
from lcdicd_zoo.models.differencing.ssim import ssim_change, ssim_map


def naive_masked_blur(x: np.ndarray, mask: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Per pixel: sum of k[dy] k[dx] x over covered in-image pixels, divided by the sum of the weights."""
    c, h, w = x.shape
    r = (len(k) - 1) // 2
    out = np.zeros_like(x)
    for v in range(h):
        for u in range(w):
            num, den = np.zeros(c), 0.0
            for dy in range(-r, r + 1):
                for dx in range(-r, r + 1):
                    yy, xx = v + dy, u + dx
                    if 0 <= yy < h and 0 <= xx < w and mask[yy, xx]:
                        wgt = k[dy + r] * k[dx + r]
                        num += wgt * x[:, yy, xx]
                        den += wgt
            out[:, v, u] = num / den if den > 1e-12 else 0.0
    return out


def test_gaussian_kernel_by_hand() -> None:
    """σ = 1: radius ceil(3) = 3, weights exp(-x²/2) / Σ; σ = 0: the identity [1]."""
    k = gaussian_kernel1d(1.0)
    raw = [math.exp(-(x**2) / 2) for x in range(-3, 4)]
    assert k.tolist() == pytest.approx([v / sum(raw) for v in raw], abs=1e-15)
    assert gaussian_kernel1d(0.0).tolist() == [1.0]
    assert gaussian_kernel1d(1.5, radius=5).numel() == 11


def test_masked_blur_equals_the_per_pixel_loop() -> None:
    gen = torch.Generator().manual_seed(0)
    x = torch.rand(2, 6, 7, generator=gen, dtype=torch.float64)
    mask = torch.rand(6, 7, generator=gen) > 0.3
    got = masked_blur(x, mask, 1.2)
    want = naive_masked_blur(x.numpy(), mask.numpy(), gaussian_kernel1d(1.2).numpy())
    np.testing.assert_allclose(got.numpy(), want, atol=1e-12)
    assert torch.equal(masked_blur(x, None, 0.0), x)


def test_normalize_colours_by_hand() -> None:
    """A channel [0, 2] has mean 1, population std 1 -> [-1, 1]; a constant channel -> 0 (never NaN)."""
    img = torch.tensor([[[0.0, 2.0]], [[5.0, 5.0]], [[1.0, 3.0]]])
    out = normalize_colours(img)
    assert out.tolist() == [[[-1.0, 1.0]], [[0.0, 0.0]], [[-1.0, 1.0]]]
    # with a mask, the statistics are those of the covered pixels; the uncovered pixel is 0
    masked = normalize_colours(torch.tensor([[[0.0, 2.0, 100.0]]]), torch.tensor([[True, True, False]]))
    assert masked.tolist() == [[[-1.0, 1.0, 0.0]]]


def test_pixel_difference_by_hand() -> None:
    """Unnormalised, σ = 0: the per-pixel difference vector (3, 4, 0) has length 5.
    Normalised: query channel [0, 2] -> [-1, 1], reference [2, 0] -> [1, -1], difference ±2 in each of the
    three equal channels -> |(2, 2, 2)| = 2√3 at both pixels."""
    q = torch.tensor([[[0.5]], [[0.5]], [[0.2]]])
    r = torch.tensor([[[0.2]], [[0.1]], [[0.2]]])
    assert pixel_difference(q * 10, r * 10, sigma=0, normalize=False).item() == pytest.approx(5.0)
    q2 = torch.tensor([[0.0, 2.0]]).expand(3, 1, 2)
    r2 = torch.tensor([[2.0, 0.0]]).expand(3, 1, 2)
    assert pixel_difference(q2, r2, sigma=0).flatten().tolist() == pytest.approx([2 * math.sqrt(3)] * 2)
    # smoothing the difference = smoothing each normalised image (linear), masked mean at the border
    gen = torch.Generator().manual_seed(1)
    a, b = torch.rand(3, 9, 8, generator=gen), torch.rand(3, 9, 8, generator=gen)
    d = (normalize_colours(a) - normalize_colours(b)).double().numpy()
    want = np.linalg.norm(naive_masked_blur(d, np.ones((9, 8), bool), gaussian_kernel1d(1.5).numpy()), axis=0)
    np.testing.assert_allclose(pixel_difference(a, b, sigma=1.5).numpy(), want, atol=1e-5)


def naive_otsu(values: np.ndarray, bins: int) -> float:
    """Every split t: weights and means of bins 0..t and t+1..; the t of largest ω0 ω1 (μ0 − μ1)²."""
    lo, hi = values.min(), values.max()
    width = (hi - lo) / bins
    idx = np.clip(np.floor((values - lo) / width), 0, bins - 1).astype(int)
    centres = lo + (np.arange(bins) + 0.5) * width
    best, best_t = -1.0, 0
    for t in range(bins - 1):
        left = idx <= t
        w0 = left.mean()
        if w0 in (0.0, 1.0):
            continue
        mu0, mu1 = centres[idx[left]].mean(), centres[idx[~left]].mean()
        between = w0 * (1 - w0) * (mu0 - mu1) ** 2
        if between > best + 1e-15:
            best, best_t = between, t
    return lo + (best_t + 1) * width


def test_otsu_by_hand_and_against_the_loop() -> None:
    """{0, 0, 0, 10, 10} on 2 bins of width 5: the only split is after bin 0 -> threshold 5."""
    assert float(otsu_threshold(torch.tensor([0.0, 0.0, 0.0, 10.0, 10.0]), bins=2)) == 5.0
    assert float(otsu_threshold(torch.full((4,), 3.0))) == 3.0  # constant: its value
    assert float(otsu_threshold(torch.empty(0))) == 0.0
    rng = np.random.default_rng(0)
    for bins in (8, 32):
        v = np.concatenate([rng.normal(1, 0.3, 300), rng.normal(4, 0.5, 100)])
        assert float(otsu_threshold(torch.from_numpy(v), bins)) == pytest.approx(
            naive_otsu(v, bins), abs=1e-9
        )


def test_cva_by_hand() -> None:
    """Magnitudes {0, 0, 0, 10, 10} (one channel differing, unnormalised): Otsu threshold 5 on 2 bins,
    so the score is ρ / 5 = {0, 0, 0, 2, 2}; a zero difference gives zeros (not 0/0)."""
    q = torch.zeros(3, 1, 5)
    q[0, 0, 3:] = 10.0
    r = torch.zeros(3, 1, 5)
    assert change_magnitude(q, r, normalize=False).flatten().tolist() == [0, 0, 0, 10, 10]
    assert cva_score(q, r, normalize=False, bins=2).flatten().tolist() == [0, 0, 0, 2, 2]
    assert torch.equal(cva_score(r, r), torch.zeros(1, 5))


def naive_ssim(x: np.ndarray, y: np.ndarray, mask: np.ndarray, sigma: float, radius: int) -> np.ndarray:
    c1, c2 = 0.01**2, 0.03**2
    k = gaussian_kernel1d(sigma, radius).numpy()
    _, h, w = x.shape
    out = np.zeros((h, w))
    for v in range(h):
        for u in range(w):
            vals = []
            for ch in range(x.shape[0]):
                ws, xs, ys = [], [], []
                for dy in range(-radius, radius + 1):
                    for dx in range(-radius, radius + 1):
                        yy, xx = v + dy, u + dx
                        if 0 <= yy < h and 0 <= xx < w and mask[yy, xx]:
                            ws.append(k[dy + radius] * k[dx + radius])
                            xs.append(x[ch, yy, xx])
                            ys.append(y[ch, yy, xx])
                ws, xs, ys = np.array(ws) / np.sum(ws), np.array(xs), np.array(ys)
                mx, my = (ws * xs).sum(), (ws * ys).sum()
                vx, vy = (ws * (xs - mx) ** 2).sum(), (ws * (ys - my) ** 2).sum()
                cov = (ws * (xs - mx) * (ys - my)).sum()
                vals.append(((2 * mx * my + c1) * (2 * cov + c2)) / ((mx**2 + my**2 + c1) * (vx + vy + c2)))
            out[v, u] = np.mean(vals)
    return out


def test_ssim_by_hand_and_against_the_loop() -> None:
    """Equal images: SSIM 1, LoC 0. Constant images 1 and 0: σ = 0, so SSIM = C1 / (1 + C1) with
    C1 = 1e-4 and LoC = 1 − 1e-4 / 1.0001 everywhere."""
    gen = torch.Generator().manual_seed(2)
    x = torch.rand(3, 7, 6, generator=gen, dtype=torch.float64)
    assert ssim_change(x, x).abs().max() < 1e-12
    ones, zeros = torch.ones(3, 4, 4, dtype=torch.float64), torch.zeros(3, 4, 4, dtype=torch.float64)
    assert ssim_change(ones, zeros).flatten().tolist() == pytest.approx([1 - 1e-4 / 1.0001] * 16)
    y = torch.rand(3, 7, 6, generator=gen, dtype=torch.float64)
    mask = torch.ones(7, 6, dtype=torch.bool)
    mask[0, :3] = False
    want = naive_ssim(x.numpy(), y.numpy(), mask.numpy(), 1.5, 5)
    np.testing.assert_allclose(ssim_map(x, y, mask).numpy(), want, atol=1e-10)


def naive_pca_kmeans(d: np.ndarray, block: int, s: int, iterations: int) -> np.ndarray:
    """Celik 2009 with loops: blocks -> PCA -> per-pixel neighbourhoods -> 2-means -> soft score."""
    h, w = d.shape
    tiles = [
        d[i : i + block, j : j + block].reshape(-1)
        for i in range(0, h - block + 1, block)
        for j in range(0, w - block + 1, block)
    ]
    tiles = np.array(tiles)
    mean = tiles.mean(0)
    cov = (tiles - mean).T @ (tiles - mean) / len(tiles)
    vals, vecs = np.linalg.eigh(cov)
    vecs = vecs[:, ::-1][:, :s]
    lo = block // 2
    padded = np.pad(d, ((lo, block - 1 - lo), (lo, block - 1 - lo)), mode="edge")
    feats, local = [], []
    for v in range(h):
        for u in range(w):
            nb = padded[v : v + block, u : u + block].reshape(-1)
            feats.append((nb - mean) @ vecs)
            local.append(nb.mean())
    feats, local = np.array(feats), np.array(local)
    lab = (local > d.mean()).astype(int)
    centres = np.stack([feats.mean(0)] * 2)
    for _ in range(iterations):
        new = centres.copy()
        for k in (0, 1):
            if (lab == k).any():
                new[k] = feats[lab == k].mean(0)
        dist = np.linalg.norm(feats[:, None] - new[None], axis=2)
        nxt = (dist[:, 1] < dist[:, 0]).astype(int)
        centres = new
        if (nxt == lab).all():
            break
        lab = nxt
    dd = d.reshape(-1)
    changed = 1 if dd[lab == 1].mean() > dd[lab == 0].mean() else 0
    dist = np.linalg.norm(feats[:, None] - centres[None], axis=2)
    du, dc = dist[:, 1 - changed], dist[:, changed]
    return (du / (du + dc)).reshape(h, w)


def test_pca_kmeans_by_hand_and_against_the_loops() -> None:
    """A 4 x 4 square of 1s in a 12 x 12 zero difference image: far background pixels score below 0.5
    (their neighbourhood is all zeros, the unchanged centre's own), the square's centre above 0.5.
    A constant difference image has one cluster: 0.5 everywhere."""
    d = torch.zeros(12, 12, dtype=torch.float64)
    d[4:8, 4:8] = 1.0
    s = pca_kmeans_score(d, block=3, n_components=2)
    assert s[0, 0] < 0.5 < s[5, 5] and s[11, 11] < 0.5
    assert torch.equal(
        pca_kmeans_score(torch.full((9, 9), 2.0)), torch.full((9, 9), 0.5, dtype=torch.float32)
    )
    rng = np.random.default_rng(3)
    noisy = rng.random((15, 13)) * 0.2
    noisy[3:8, 5:11] += 1.0
    got = pca_kmeans_score(torch.from_numpy(noisy), block=5, n_components=3).numpy()
    np.testing.assert_allclose(got, naive_pca_kmeans(noisy, 5, 3, 30), atol=1e-9)
