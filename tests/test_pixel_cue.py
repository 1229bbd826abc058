"""fusion=*_cells (docs/architecture.md §6.16): per-cell distances, pasting cells onto pixels (hand-worked
and a naive per-pixel loop), the sharpening rule, and the detector path."""

from __future__ import annotations

import pytest
import torch

from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion import MaxFusion, MinPooling, RRFFusion, fuse_and_pool
from lcdicd_zoo.fusion.pixel_cue import CellCueFusion, cell_distances, paste_cells
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals import Grid5Proposals
from lcdicd_zoo.retrieval import FeatureDatabase


def test_cell_distances_by_hand() -> None:
    """Layout (C=2, h=1, w=2), flattened channel-major [c0w0, c0w1, c1w0, c1w1]. Query [0, 3, 0, 4],
    matched [3, 3, 4, 4]: cell 0 = |(0, 0) - (3, 4)| = 5, cell 1 = |(3, 4) - (3, 4)| = 0."""
    got = cell_distances(torch.tensor([[0.0, 3, 0, 4]]), torch.tensor([[[3.0, 3, 4, 4]]]), (2, 1, 2))
    assert got.tolist() == [[[[5.0, 0.0]]]]


def test_paste_cells_by_hand() -> None:
    """A 1 x 4 image. Box [0, 4) with cells [1, 3] covers pixels 0-1 with 1 and 2-3 with 3; box [2, 4)
    with cells [5, 7] covers pixel 2 with 5 and 3 with 7. Means: [1, 1, (3 + 5) / 2, (3 + 7) / 2]."""
    boxes = torch.tensor([[0.0, 0, 4, 1], [2, 0, 4, 1]])
    cells = torch.tensor([[[[1.0, 3.0]], [[5.0, 7.0]]]])  # (Y=1, n=2, h=1, w=2)
    assert paste_cells(boxes, cells, 1, 4).tolist() == [[[1.0, 1.0, 4.0, 5.0]]]


def test_paste_cells_against_a_naive_loop() -> None:
    """Random fractional boxes on 9 x 11 pixels, 3 x 2 cells: each pixel the mean over the boxes whose
    pixel-centre range holds it of the cell roi_align's bin puts it in; 0 for no box."""
    g = torch.Generator().manual_seed(5)
    xy = torch.rand(5, 2, generator=g) * torch.tensor([8.0, 6.0])
    boxes = torch.cat([xy, xy + 1.5 + torch.rand(5, 2, generator=g) * 4], dim=1)
    cells = torch.rand(2, 5, 3, 2, generator=g, dtype=torch.float64)
    got = paste_cells(boxes, cells, 9, 11)
    for y in range(2):
        for v in range(9):
            for u in range(11):
                vals = []
                for j, (x0, y0, x1, y1) in enumerate(boxes.double().tolist()):
                    if x0 <= u + 0.5 < x1 and y0 <= v + 0.5 < y1:
                        c = min(max(int((u + 0.5 - x0) / (x1 - x0) * 2), 0), 1)
                        r = min(max(int((v + 0.5 - y0) / (y1 - y0) * 3), 0), 2)
                        vals.append(float(cells[y, j, r, c]))
                want = sum(vals) / len(vals) if vals else 0.0
                assert abs(float(got[y, v, u]) - want) < 1e-12, (y, v, u)


def test_sharpen_by_hand_and_its_checks() -> None:
    """LoC [2, 2, 9, 9], cue [1, 1, 4, 5], weight 1, max cue 5: [2 * 1.2, 2 * 1.2, 9 * 1.8, 9 * 2] =
    [2.4, 2.4, 16.2, 18]; a zero cue leaves LoC as it is; a score rule or a negative weight is refused."""
    fusion = CellCueFusion(MaxFusion())
    out = fusion.sharpen(torch.tensor([[2.0, 2, 9, 9]]), torch.tensor([[1.0, 1, 4, 5]]))
    assert torch.allclose(out, torch.tensor([[2.4, 2.4, 16.2, 18.0]]))
    assert torch.equal(fusion.sharpen(torch.tensor([[2.0, 3]]), torch.zeros(1, 2)), torch.tensor([[2.0, 3]]))
    with pytest.raises(ValueError, match="rank rule"):
        CellCueFusion(RRFFusion())
    with pytest.raises(ValueError, match="weight"):
        CellCueFusion(MaxFusion(), weight=-1)


def _detector(fusion, feature=None) -> tuple[LCDICDDetector, torch.Tensor]:  # noqa: ANN001
    g = torch.Generator().manual_seed(2)
    feature = feature or ThumbnailFeature((2, 2))
    db = FeatureDatabase(torch.arange(6), torch.randn(6, 6, feature.dim, generator=g))
    det = LCDICDDetector(Grid5Proposals(), feature, fusion, MinPooling(), n_hypotheses=3, progress=False)
    det.index.build(db)
    return det, torch.rand(3, 24, 32, generator=g)


def test_detector_cells_path_weight_zero_is_the_base_rule_and_weight_one_is_the_naive_rule() -> None:
    """weight 0: bit-identical to max fusion's shared-grid path. weight 1: each hypothesis's max map
    times (1 + cue / max cue), the cue pasted from the cells of each part and its nearest hypothesis part
    (found here by a loop), min-pooled."""
    base, image = _detector(MaxFusion())
    zero, _ = _detector(CellCueFusion(MaxFusion(), weight=0.0))
    assert torch.equal(zero.locate(image).loc, base.locate(image).loc)
    one, _ = _detector(CellCueFusion(MaxFusion(), weight=1.0))
    pred = one.locate(image)
    boxes, feats = one.encode(image)
    found = one.index.lcd(feats, 3, one.weights)
    maps = MaxFusion()(boxes, one.index.ranks(found), 24, 32, worst_rank=found.num_entries)
    db = one.index.database
    matched = torch.zeros(3, feats.shape[0], feats.shape[1])
    for y, row in enumerate(db.rows_of(found.hypothesis_ids).tolist()):
        for j in range(feats.shape[0]):
            d = [float(torch.dist(feats[j], db.feats[row, k])) for k in range(db.feats.shape[1])]
            matched[y, j] = db.feats[row, d.index(min(d))]
    cue = paste_cells(boxes, cell_distances(feats, matched, (3, 2, 2)), 24, 32)
    want = MinPooling()((maps.double() * (1 + cue / cue.max())).float(), None)
    assert torch.allclose(pred.loc, want, rtol=1e-6)
    assert not torch.equal(pred.loc, base.locate(image).loc)
    ranks, n = one.index.ranks(found), found.num_entries
    blocks = fuse_and_pool(MaxFusion(), MinPooling(), boxes, ranks, 24, 32, worst_rank=n, scores=None)
    assert len(torch.unique(pred.loc)) > len(torch.unique(blocks))  # sharper: fewer ties


def test_a_feature_without_cells_is_refused() -> None:
    class Flat(ThumbnailFeature):
        cell_layout = None

    with pytest.raises(ValueError, match="cell layout"):
        LCDICDDetector(Grid5Proposals(), Flat.__new__(Flat), CellCueFusion(MaxFusion()), MinPooling())
