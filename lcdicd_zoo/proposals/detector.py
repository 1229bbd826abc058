"""``proposal=detector``: a detection network's boxes, class-agnostic, plus grid5 (docs/architecture.md §6.1).

Per image: the network's detections of any class, those scoring at least ``score_threshold``, NMS at
``nms_iou`` over all classes together, the ``top_k`` best; boxes = grid5's six (box 0 the full image),
then these, best first, clipped to the image. The network (``architecture``, ``weights``):

- ``architecture=proposal_net`` (the default): the package's own :class:`ObjectnessNet`;
  ``weights=null`` is the model ``train model=proposal_net`` fits on the benchmark's train images'
  object boxes, else its train pairs' change boxes (the cache entry, or trained now unless
  ``eval.train_missing=false``), a path a state dict of that network (``proposal_net.module.net``'s
  shape);
- ``architecture=<a torchvision.models.detection builder>`` (``fasterrcnn_mobilenet_v3_large_fpn``,
  ``fcos_resnet50_fpn``, ``retinanet_resnet50_fpn``, ...): ``weights=DEFAULT`` (or another weights
  name) is torchvision's file, from the torch hub cache or downloaded (offline: one error line saying
  where to put it), a path a state dict of that model.

Nothing is loaded until :meth:`DetectorProposals.prepare` (``eval``, ``predict`` and the online map
call it before any image is proposed).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, ClassVar, Protocol, runtime_checkable

import torch
from torch import Tensor, nn
from torchvision.ops import batched_nms, clip_boxes_to_image, nms

from lcdicd_zoo.context import LearnedWeights, RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.features.torchvision_backbone import read_state_dict, torchvision_weights
from lcdicd_zoo.markers import Count, NonNegativeInt, Rule, Unit
from lcdicd_zoo.proposals.base import as_boxes, grid5_rows
from lcdicd_zoo.store.digest import file_digest
from lcdicd_zoo.store.keys import class_key

OWN = "proposal_net"


@runtime_checkable
class ProposalTrainable(LearnedWeights, Protocol):
    """What ``architecture=proposal_net`` needs of its trainable (``models/proposal_net/trainable.py``)."""

    def load_file(self, path: Path, what: str) -> nn.Module:
        """A network of this config with the state dict in ``path``; a UserError naming ``what`` if not."""
        ...

    def check_data(self, bench: Benchmark) -> None:
        """A UserError if ``bench`` has nothing to train the network on."""
        ...


def _is_path(weights: str) -> bool:
    return bool(Path(weights).suffix) or "/" in weights


def _named(value: str) -> str | None:
    return None if value else "empty"


@dataclass(frozen=True)
class DetectorProposals:
    """grid5 plus at most ``top_k`` detections scoring ``>= score_threshold``, after class-agnostic NMS."""

    model: Any = None  # ``${proposal_net}``: its net's shape and cache entry
    # proposal_net, or a torchvision.models.detection builder name
    architecture: Annotated[str, Rule(_named, what="a model name")] = OWN
    weights: str | None = None  # null: proposal_net trained on the train role; a state-dict path; DEFAULT
    score_threshold: Unit = 0.02  # detections scoring below this are dropped (conf/proposal/detector.yaml)
    top_k: NonNegativeInt = 20  # most detection boxes per image (after NMS), best first
    nms_iou: Unit = 0.5  # a box overlapping a better one by more IoU than this is dropped
    candidates: Count = 100  # heat-map peaks decoded per image before the threshold (proposal_net)

    reads_image: ClassVar[bool] = True
    reads_ground_truth: ClassVar[bool] = False

    _net: Any = field(default=None, init=False, repr=False, compare=False)
    _weights_id: str | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.weights is None and self.architecture != OWN:
            raise ConfigError(
                f"proposal.weights=null trains proposal_net; proposal.architecture={self.architecture} "
                "needs proposal.weights=DEFAULT (torchvision's, needs internet or the hub cache) or a "
                "state-dict file"
            )
        if self.architecture == OWN and self.weights is not None and not _is_path(str(self.weights)):
            raise ConfigError(
                f"proposal.weights={self.weights}: proposal_net has no torchvision weights; use null "
                "(trained on the train role) or a state-dict file"
            )
        if self.architecture == OWN and not isinstance(self.model, ProposalTrainable):
            raise ConfigError("proposal.model: expected the proposal_net model config (${proposal_net})")

    # ------------------------------------------------------------------------------------ the network

    def check_data(self, bench: Benchmark) -> None:
        """Training proposal_net needs object boxes or train pairs (its ``check_data``): refused before
        any component of the run trains; given weights need nothing."""
        if self.architecture == OWN and self.weights is None and not self.model.checkpoint:
            self.model.check_data(bench)

    def prepare(self, bench: Benchmark | None, context: RunContext) -> None:
        """Load the network (find or train proposal_net with ``weights=null``) once."""
        if self._net is not None:
            return
        net, weights_id = self._load(bench, context)
        object.__setattr__(self, "_net", net.eval().to(context.device))
        object.__setattr__(self, "_weights_id", weights_id)

    def _load(self, bench: Benchmark | None, context: RunContext) -> tuple[nn.Module, str]:
        if self.architecture == OWN:
            if self.weights is None:
                if bench is None:
                    raise UserError("proposal.weights=null trains proposal_net on a benchmark; none given")
                folder = context.weights(self.model, bench)
                return self.model.load(folder), f"trained:{file_digest(self.model.weights_file(folder))}"
            path = Path(str(self.weights)).expanduser()
            return self.model.load_file(path, f"proposal.weights={path}"), f"file:{self._digest(path)}"
        return self._torchvision(), f"{self.architecture}:{self._weights_name()}"

    def _digest(self, path: Path) -> str:
        if not path.is_file():
            raise UserError(f"proposal.weights={path}: no such file (a state dict saved with torch.save)")
        return file_digest(path)

    def _weights_name(self) -> str:
        w = str(self.weights)
        return f"file:{self._digest(Path(w).expanduser())}" if _is_path(w) else w

    def _torchvision(self) -> nn.Module:
        import torchvision

        try:
            model = torchvision.models.get_model(self.architecture, weights=None, weights_backbone=None)
        except (ValueError, TypeError) as exc:
            raise ConfigError(f"proposal.architecture={self.architecture}: {exc}") from None
        w = str(self.weights)
        if _is_path(w):
            path = Path(w).expanduser()
            self._digest(path)
            state = read_state_dict(path, f"proposal.weights={w}")
        else:
            state = torchvision_weights(self.architecture, w, key="proposal.weights")
        try:
            model.load_state_dict(state, strict=True)
        except (RuntimeError, AttributeError, TypeError) as exc:
            raise UserError(
                f"proposal.weights={w}: does not fit {self.architecture}: {str(exc)[:300]}"
            ) from None
        return model

    def fingerprint(self) -> dict[str, Any]:
        """The map-feature cache key: the post-processing and the weights actually loaded."""
        if self._weights_id is None:
            raise RuntimeError("prepare() first: the fingerprint includes the weights")
        return {
            "_target_": class_key(self),  # its path before the move (store.keys.KEYED_AS)
            **{
                f.name: getattr(self, f.name)
                for f in dataclasses.fields(self)
                if f.init and f.name != "model"
            },
            "weights": self._weights_id,
        }

    # ------------------------------------------------------------------------------------ the boxes

    @torch.no_grad()
    def detections(self, image: Tensor) -> tuple[Tensor, Tensor]:
        """The network's raw (k, 4) XYXY boxes in image pixels and (k,) scores, any class merged."""
        if self._net is None:
            raise RuntimeError("prepare() first: no proposal network loaded")
        h, w = int(image.shape[-2]), int(image.shape[-1])
        dev = next(self._net.parameters()).device
        if self.architecture == OWN:  # the net is proposal_net's ObjectnessNet
            ih, iw = self._net.input_size
            x = torch.nn.functional.interpolate(
                image[None].to(dev, torch.float32), size=(ih, iw), mode="area"
            )  # as the train images were resized (cv2's INTER_AREA)
            boxes, scores = self._net.detect(x, self.candidates)
            boxes = boxes * torch.tensor([w / iw, h / ih, w / iw, h / ih], device=dev)
            return boxes.double().cpu(), scores.double().cpu()
        out = self._net([image.to(dev, torch.float32)])[0]
        keep = batched_nms(out["boxes"], out["scores"], out["labels"], 1.0)  # just the order
        return out["boxes"][keep].double().cpu(), out["scores"][keep].double().cpu()

    def scored(self, image: Tensor) -> tuple[Tensor, Tensor]:
        """The kept detections (k, 4) and their scores (k,), best first (threshold, NMS, top-K)."""
        boxes, scores = self.detections(image)
        return self.postprocess(boxes, scores, (int(image.shape[-2]), int(image.shape[-1])))

    def postprocess(self, boxes: Tensor, scores: Tensor, hw: tuple[int, int]) -> tuple[Tensor, Tensor]:
        """Clip to the image, drop empty boxes and scores below the threshold, class-agnostic NMS, top-K."""
        boxes = clip_boxes_to_image(boxes.double(), hw)
        ok = (scores >= self.score_threshold) & (boxes[:, 2] > boxes[:, 0]) & (boxes[:, 3] > boxes[:, 1])
        boxes, scores = boxes[ok], scores[ok].double()
        keep = nms(boxes, scores, self.nms_iou)[: self.top_k]  # by score, best first
        return boxes[keep], scores[keep]

    def boxes(self, image: Tensor, annotations: Sequence[Any] | None = None) -> Tensor:
        h, w = int(image.shape[-2]), int(image.shape[-1])
        found, _ = self.scored(image)
        return as_boxes(torch.cat([torch.tensor(grid5_rows(w, h), dtype=torch.float64), found]))
