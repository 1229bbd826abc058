"""Thresholds on LoC maps without labels: positions in the global score range, and its equal-width bins.

A method's LoC has its own scale (ranks, reconstruction errors, probabilities), so a fixed threshold
is given as a fraction ``tau`` of the label-free range [lo, hi] of all evaluated maps (their global
min and max): ``t = lo + tau * (hi - lo)``, a pixel is predicted changed when ``LoC >= t``. Curves
(F1max, AUPRO) use the ``B`` equal-width bins of [lo, hi]: bin ``floor((s - lo) * B / (hi - lo))``
clamped to [0, B - 1] (all scores in bin 0 when hi = lo); predicting "changed" for bins >= b is the
threshold at edge ``lo + b (hi - lo) / B``, b = 0 .. B (b = B predicts nothing).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from lcdicd_zoo.evaluation.inputs import ProtocolInputError


@dataclass(frozen=True)
class ScoreRange:
    lo: float
    hi: float

    def __post_init__(self) -> None:
        if not (self.lo <= self.hi and torch.isfinite(torch.tensor([self.lo, self.hi])).all()):
            raise ProtocolInputError(f"score range needs finite lo <= hi, got [{self.lo}, {self.hi}]")

    def absolute(self, tau: float) -> float:
        """The LoC value at fraction ``tau`` of the range."""
        return self.lo + float(tau) * (self.hi - self.lo)

    def relative(self, t: float) -> float:
        """The fraction of the range at LoC value ``t`` (0 when the range is one value)."""
        return (t - self.lo) / (self.hi - self.lo) if self.hi > self.lo else 0.0

    def bins(self, loc: Tensor, num_bins: int) -> Tensor:
        """int64 bin index of every score (see the module docstring), computed in the map's floating
        dtype: monotone in the score, so binning only merges neighbours, never reorders."""
        scale = num_bins / (self.hi - self.lo) if self.hi > self.lo else 0.0
        return loc.sub(self.lo).mul_(scale).floor_().clamp_(0, num_bins - 1).long()

    @staticmethod
    def at_least(loc: Tensor, t: float) -> Tensor:
        """Bool ``loc >= t`` exactly for the real number ``t``, in the map's dtype: a float32 score is
        >= t iff it is >= the smallest float32 that is >= t."""
        if loc.dtype == torch.float64:
            return loc >= t
        tt = torch.tensor(t, dtype=torch.float64).to(loc.dtype)
        if float(tt) < t:
            tt = torch.nextafter(tt, torch.tensor(float("inf"), dtype=loc.dtype))
        return loc >= tt

    def edge(self, b: int, num_bins: int) -> float:
        """The LoC value of bin edge ``b``."""
        return self.lo + b * (self.hi - self.lo) / num_bins
