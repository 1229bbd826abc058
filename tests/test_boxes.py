"""The pixel-membership rule of boxes, against a naive per-pixel reference."""

from __future__ import annotations

import torch

from lcdicd_zoo.data.boxes import box_mask, box_pixel_ranges


def naive_mask(boxes: list[list[float]], h: int, w: int) -> torch.Tensor:
    """Per-pixel loop: centre (u+.5, v+.5) in [x0,x1) x [y0,y1); an empty box gets its centre's pixel."""
    m = torch.zeros(h, w, dtype=torch.bool)
    for x0, y0, bw, bh in boxes:
        x1, y1 = x0 + bw, y0 + bh
        hit = False
        for v in range(h):
            for u in range(w):
                if x0 <= u + 0.5 < x1 and y0 <= v + 0.5 < y1:
                    m[v, u] = hit = True
        if not hit:
            # per-axis rule: an axis with no centre inside takes the centre's pixel on that axis
            us = [u for u in range(w) if x0 <= u + 0.5 < x1] or [min(max(int((x0 + x1) // 2), 0), w - 1)]
            vs = [v for v in range(h) if y0 <= v + 0.5 < y1] or [min(max(int((y0 + y1) // 2), 0), h - 1)]
            for v in vs:
                for u in us:
                    m[v, u] = True
    return m


def test_hand_worked_ranges() -> None:
    """xywh [2, 3, 10, 8] = [2, 12) x [3, 11): x centres 2.5..11.5 -> u in [2, 12); v in [3, 11).
    [0.6, 0.4, 0.8, 1.2] = [0.6, 1.4) x [0.4, 1.6): x centres 0.5 < 0.6 no, 1.5 >= 1.4 no -> empty, so
    the pixel holding the centre x 1.0 -> u = 1; y: 0.5 and 1.5 in [0.4, 1.6) -> v in [0, 2)."""
    r = box_pixel_ranges(torch.tensor([[2.0, 3.0, 10.0, 8.0], [0.6, 0.4, 0.8, 1.2]]), 30, 40)
    assert r.tolist() == [[2, 3, 12, 11], [1, 0, 2, 2]]
    assert int(box_mask(torch.tensor([[0.6, 0.4, 0.8, 1.2]]), 30, 40).sum()) == 2


def test_mask_matches_naive_reference_on_random_boxes() -> None:
    g = torch.Generator().manual_seed(0)
    h, w = 17, 23
    for _ in range(20):
        n = int(torch.randint(0, 5, (1,), generator=g))
        xy = torch.rand(n, 2, generator=g) * torch.tensor([w, h])
        wh = torch.rand(n, 2, generator=g) * torch.tensor([w, h]) * 0.5 + 0.05
        boxes = torch.cat([xy, (xy + wh).minimum(torch.tensor([w, h])) - xy], 1)  # xywh, inside the image
        expected = naive_mask(boxes.tolist(), h, w)
        assert torch.equal(box_mask(boxes, h, w), expected)
