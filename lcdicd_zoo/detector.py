"""The one interface every change detector answers (docs/architecture.md §5).

A detector is prepared once on a benchmark's map, then asked per query for a likelihood-of-change
(LoC) map of the query's native size (float, higher = more likely changed) and, where it retrieves,
its ranked viewpoint hypotheses. The protocol code sees nothing else of a method.

Two settings go through the same call: ``gt_viewpoint`` (the detector is handed the GT reference id
and must use it as its single hypothesis) and ``simultaneous`` (``gt_reference_id`` is None; the
detector finds its own hypotheses in ``database_ids``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark, ImageRecord

#: how a query's reference is known: found by the method (LCD) or given (the GT one); ``eval.setting``
Setting = Literal["simultaneous", "gt_viewpoint"]
SETTINGS = get_args(Setting)


@dataclass
class Query:
    """One query as the protocol hands it to a detector."""

    record: ImageRecord
    image: torch.Tensor  # (3, H, W) float in [0, 1], native size
    database_ids: torch.Tensor  # (N,) long: the map image ids this query may retrieve from
    gt_reference_id: int | None  # set in the gt_viewpoint setting only


@dataclass
class Prediction:
    """A detector's answer for one query."""

    loc: torch.Tensor  # (H, W) float, the query's native size; higher = more likely changed
    hypothesis_ids: torch.Tensor | None = None  # (Y,) long map image ids, best first (retrieving methods)
    hypothesis_scores: torch.Tensor | None = None  # (Y,) float, the method's own score of each hypothesis
    timings: dict[str, float] = field(default_factory=dict)  # seconds per stage for this query


class ChangeDetector(ABC):
    """Base class of every method in the zoo; its name is the name of its ``conf/method/`` file."""

    #: whether ``predict`` returns viewpoint hypotheses (then LCD metrics are reported)
    retrieves: bool = False
    #: whether it reads the benchmark's annotations (a sanity ceiling; ``predict`` refuses it)
    reads_ground_truth: bool = False
    #: whether its map of a (query, GT reference) pair is defined with the two images exchanged (the
    #: reference asked as a query, the query as its given reference): temporal consistency is measured
    #: for these methods only (``evaluation.protocol.temporal``)
    swaps: bool = False

    def prepare(self, bench: Benchmark, context: RunContext) -> None:  # noqa: B027 - optional hook
        """Called once before any query (index the map, load or train artefacts)."""

    def grow_map(self, map_ids: list[int]) -> None:  # noqa: B027 - optional hook
        """Sequential protocol: from now on the map holds exactly ``map_ids`` (a growing set, sorted).

        A method with a map index adds the new images; one that keeps no map may ignore it (its
        queries' ``database_ids`` still hold only these images).
        """

    @abstractmethod
    def predict(self, query: Query) -> Prediction:
        """The LoC map (and hypotheses) of one query."""

    def diagnostics(self) -> dict[str, Any]:
        """Counts the method keeps over a run (e.g. failed registrations), read once after the last
        query and written to ``metrics.json`` under ``methods.<name>.diagnostics`` (omitted when empty)."""
        return {}
