"""``method=fc_siam_diff`` / ``fc_siam_conc`` / ``siam_resnet``: a trained siamese network as a
reference-based change detector (architecture §6.14).

The references come from the shared retrieval step in the simultaneous setting and are the GT
reference in the gt_viewpoint setting (:class:`~lcdicd_zoo.models.reference.detector.ReferenceDetector`);
each (query, reference) pair is resized to the network's ``input_size``, the change probability
(sigmoid of the logits) resized back to the query's pixels is the pair's LoC, and the pairs' maps are
pooled pixel-wise. ``prepare`` takes the network from ``<model>.checkpoint``, else the model cache for
this benchmark and config, else trains it on the train pairs (unless ``eval.train_missing=false``).
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.models.reference.detector import ReferenceDetector
from lcdicd_zoo.models.siamese.torch_model import change_probability
from lcdicd_zoo.models.siamese.trainable import SiameseTrainable
from lcdicd_zoo.registration.homography import HomographyRegistration
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval
from lcdicd_zoo.training import find_or_fit


class SiameseDetector(ReferenceDetector):
    def __init__(
        self,
        model: SiameseTrainable,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
    ) -> None:
        super().__init__(retrieval, pooling, registration, uncovered_loc)
        self.model = model
        self.net: torch.nn.Module | None = None

    @property
    def name(self) -> str:
        return self.model.name

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        if not self.model.checkpoint:
            self.model.check_data(bench)
        # the network first: a given one that does not fit is refused before the map is encoded
        self.net = self.model.load(find_or_fit(self.model, bench, context)).to(context.device)
        super().prepare(bench, context)

    @torch.no_grad()
    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        if self.net is None:
            raise RuntimeError("prepare() first: no network loaded")
        device = next(self.net.parameters()).device
        ref, qry = (x.float()[None].to(device) for x in (reference, query))
        return change_probability(self.net, ref, qry, self.model.input_size)[0, 0]
