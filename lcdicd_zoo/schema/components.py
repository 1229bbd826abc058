"""Schemas of the shipped components (models, methods, features), keyed by their ``_target_``.

A node whose ``_target_`` is one of these classes is checked key by key; any other ``_target_`` (a
user's own component, README "Add a feature extractor") is left to its own constructor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any, Literal

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.schema.common import (
    MAX_CLUSTERS,
    MAX_DIM,
    Batch,
    Channels,
    Count,
    Dim,
    Epochs,
    NonNegativeInt,
    PositiveInt,
    Side,
)
from lcdicd_zoo.schema.construct import (
    check_built,
    check_keys,
    check_object,
    check_optimizer,
    check_scheduler,
)
from lcdicd_zoo.schema.paths import EXPORTED_MODEL
from lcdicd_zoo.schema.types import Custom, Len, Limit, Max, Min, Rule, check

Size = Annotated[list[Side], Len(2, 2)]
Optimizer = Annotated[Any, Custom(check_optimizer)]
Scheduler = Annotated[Any, Custom(check_scheduler)]
Built = Annotated[Any, Custom(check_object)]


def _component(node: Any, key: str) -> None:
    check_component(node, key)  # a nested component (defined below the schemas that refer to it)


def _optional_component(node: Any, key: str) -> None:
    if node is not None:
        check_component(node, key)


Fraction = Annotated[float, Min(0), Max(1, open=True)]
Weight = Annotated[float, Min(0)]
Checkpoint = Annotated[str, EXPORTED_MODEL] | None
NORMS = Literal["batch", "instance", "group", "none"]


@dataclass
class ConvAENet:
    """``module.net``: the plain autoencoder (``ConvAutoencoder``)."""

    _target_: str
    channels: Annotated[list[Channels], Len(1)]
    kernel_size: Annotated[int, Min(1), Rule(lambda v: None if v % 2 else "even", what="an odd positive int")]
    norm: NORMS
    input_size: Size
    in_channels: PositiveInt = 3

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        factor = 2 ** len(node["channels"])
        h, w = node["input_size"]
        if h % factor or w % factor:
            raise ConfigError(
                f"{key}.input_size: {[h, w]} must be divisible by 2**len(channels) = {factor} "
                f"({len(node['channels'])} stride-2 stages)"
            )


@dataclass
class AEModule:
    """``module``: the LightningModule (``GenericAE``); its optimiser and schedule are free configs."""

    _target_: str
    net: ConvAENet
    optimizer: Optimizer
    scheduler: Scheduler = None
    n_previews: PositiveInt = 8


@dataclass
class GenericAEModel:
    """``conf/model/generic_ae.yaml``."""

    _target_: str
    _recursive_: bool
    name: str
    module: AEModule
    max_epochs: Epochs
    batch_size: Batch
    val_fraction: Fraction
    num_workers: NonNegativeInt = 0
    checkpoint: Checkpoint = None


@dataclass
class Descriptor:
    kind: Literal["thumbnail", "generic_ae"]
    size: Size


@dataclass
class KMeans:
    n_init: PositiveInt
    max_iter: PositiveInt


@dataclass
class TrainingBudget:
    """``ae_baseline.budget`` / ``shared_budget`` (``lcdicd_zoo.training.budget.Budget``)."""

    kind: Literal["epochs", "steps", "converge"]
    epochs: Epochs = 12
    steps: Count = 300
    patience: PositiveInt = 3
    window: PositiveInt = 10
    min_delta: Annotated[float, Min(0), Max(1, open=True)] = 0.01


@dataclass
class AEBaselineModel:
    """``conf/model/ae_baseline.yaml``."""

    _target_: str
    _recursive_: bool
    name: str
    k: Annotated[int, Min(1), Limit(MAX_CLUSTERS)]
    variant: Literal["generic", "season_specific"]
    descriptor: Descriptor
    kmeans: KMeans
    module: AEModule
    budget: TrainingBudget
    batch_size: Batch
    init: Literal["scratch", "shared", "generic_ae"] = "scratch"
    shared_budget: TrainingBudget | None = None
    generic_ae: Any = None
    num_workers: NonNegativeInt = 0
    inner_progress: bool = False
    checkpoint: Checkpoint = None


@dataclass
class BowDetector:
    """``bow_vocab.detector``: OpenCV ORB / SIFT settings."""

    kind: Literal["orb", "sift"]
    n_features: PositiveInt
    fast_threshold: PositiveInt
    edge_threshold: NonNegativeInt
    patch_size: Annotated[int, Min(2)]
    n_levels: PositiveInt
    scale_factor: Annotated[float, Min(1, open=True)]
    contrast_threshold: Annotated[float, Min(0)]


@dataclass
class BowVocabModel:
    """``conf/model/bow_vocab.yaml``."""

    _target_: str
    name: str
    size: Size
    words: Annotated[int, Min(2), Limit(MAX_DIM)]
    detector: BowDetector
    max_descriptors: Count
    max_iter: PositiveInt
    checkpoint: Checkpoint = None

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        if node["max_descriptors"] < node["words"]:
            raise ConfigError(
                f"{key}.max_descriptors: {node['max_descriptors']} is fewer than words={node['words']}"
            )


@dataclass
class ObjectnessNet:
    """``proposal_net.module.net``: the plain CenterNet (``ObjectnessNet``)."""

    _target_: str
    channels: Annotated[list[Channels], Len(2)]
    head_channels: Channels
    input_size: Size

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        ConvAENet.check_node(node, key)  # the same rule: every stage halves the size exactly


@dataclass
class ProposalNetModule:
    """``proposal_net.module``: the LightningModule (``ProposalNet``); optimiser, schedule: free configs."""

    _target_: str
    net: ObjectnessNet
    optimizer: Optimizer
    scheduler: Scheduler = None
    size_weight: Weight = 0.1


@dataclass
class ProposalNetModel:
    """``conf/model/proposal_net.yaml``."""

    _target_: str
    _recursive_: bool
    name: str
    module: ProposalNetModule
    max_epochs: Epochs
    batch_size: Batch
    val_fraction: Fraction
    flip: bool = True
    checkpoint: Checkpoint = None


@dataclass
class PlaceNetNet:
    """``place_net.module.net``: the plain network (``PlaceNet``)."""

    _target_: str
    channels: Annotated[list[Channels], Len(1)]
    dim: Dim
    input_size: Size
    pool: Literal["gem", "flatten"] = "flatten"
    p: Annotated[float, Min(0, open=True)] = 3.0

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        ConvAENet.check_node(node, key)  # the same rule: every stage halves the size exactly


@dataclass
class PlaceNetModule:
    """``place_net.module``: the LightningModule (``PlaceNetModule``); loss, miner, optimiser and
    schedule are free configs (pytorch-metric-learning's and torch's own classes)."""

    _target_: str
    net: PlaceNetNet
    loss: Built
    optimizer: Optimizer
    miner: Built = None
    scheduler: Scheduler = None


@dataclass
class PlaceNetAugment:
    """``place_net.augment``: half-ranges of the per-crop jitter."""

    shift: Annotated[float, Min(0)]
    scale: Annotated[float, Min(0)]
    brightness: Annotated[float, Min(0), Max(1)]
    contrast: Annotated[float, Min(0), Max(1)]
    saturation: Annotated[float, Min(0), Max(1)]


@dataclass
class PlaceNetModel:
    """``conf/model/place_net.yaml``."""

    _target_: str
    _recursive_: bool
    name: str
    proposal: Any  # the run's proposal config, checked as `proposal`
    module: PlaceNetModule
    max_epochs: Epochs
    batch_classes: Annotated[int, Min(2)]
    augment: PlaceNetAugment | None = None
    num_workers: NonNegativeInt = 0
    checkpoint: Checkpoint = None


@dataclass
class DetectorProposals:
    """``conf/proposal/detector.yaml``; its network's config is ``proposal_net.*`` (checked as a model)."""

    _target_: str
    model: ProposalNetModel
    architecture: Annotated[str, Rule(lambda v: None if v else "empty", what="a model name")]
    weights: str | None
    score_threshold: Annotated[float, Min(0), Max(1)]
    top_k: NonNegativeInt
    nms_iou: Annotated[float, Min(0), Max(1)]
    candidates: Count = 100


@dataclass
class LCDICDMethod:
    """``conf/method/lcdicd.yaml``; its components are checked by their own ``_target_``."""

    _target_: str
    proposal: Any
    feature: Any
    fusion: Any
    pooling: Any
    n_hypotheses: Count
    w_full: Weight
    w_opr: Weight
    squared: bool
    index: Annotated[Any, Custom(_component)]  # conf/index/: built (construct.py)
    batch_images: Batch
    cache_features: bool
    progress: bool
    opr_weighting: Literal["paper_total", "per_part"] = "paper_total"
    reference_parts: Annotated[Any, Custom(_optional_component)] = None  # conf/reference_parts/


@dataclass
class ReferencePartsConfig:
    """``conf/reference_parts/*.yaml`` (``method.lcdicd.reference_parts``)."""

    _target_: str
    alignment: Literal["parts", "identity"] = "parts"
    top: Count | None = None
    min_matches: Count = 4
    ransac_px: Annotated[float, Min(0, open=True)] = 10.0
    max_area_ratio: Annotated[float, Min(1)] = 2.0
    min_side: Weight = 1.0


@dataclass
class AEBaselineMethod:
    _target_: str
    model: Any
    selection: Literal["auto", "gt_reference", "nearest_centroid"]


@dataclass
class RandomMethod:
    _target_: str
    seed: Annotated[int, Min(0), Max(2**32 - 1)]


@dataclass
class OracleMethod:
    _target_: str


@dataclass
class ThumbnailFeature:
    _target_: str
    size: Size
    grey: bool
    zero_mean: bool
    normalize: bool


@dataclass
class GenericAEFeature:
    _target_: str
    model: Any
    normalize: bool
    map_layers: Annotated[list[PositiveInt], Len(1)] = (2,)  # feature_map: encoder stages of the dense map


@dataclass
class HOGFeature:
    """``conf/feature/hog.yaml``."""

    _target_: str
    size: Size
    cell: PositiveInt
    block: PositiveInt
    bins: PositiveInt
    signed: bool
    interpolation: Literal["hard", "linear"]
    clip: Annotated[float, Min(0, open=True)]
    grey: bool
    normalize: bool

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        cells = [s // node["cell"] for s in node["size"]]
        if min(cells) < node["block"]:
            raise ConfigError(
                f"{key}.size: {node['size']} holds {cells} cells of {node['cell']} px, fewer than one "
                f"block of {node['block']} x {node['block']} cells"
            )


@dataclass
class ColourHistogram:
    """``conf/feature/colour_hist.yaml``."""

    _target_: str
    size: Size
    space: Literal["hsv", "opponent", "rgb"]
    bins: Annotated[list[PositiveInt], Len(3, 3)]
    mode: Literal["joint", "per_channel"]
    binning: Literal["hard", "soft"]
    norm: Literal["l1", "l2"]


@dataclass
class TorchvisionFeature:
    """``conf/feature/torchvision.yaml``; ``arch``, ``layer`` and ``weights`` are checked when it is built."""

    _target_: str
    arch: str
    weights: str
    layer: str
    size: Size
    normalize: bool
    seed: int
    pool: Literal["gem", "avg"] = "gem"
    p: Annotated[float, Min(0, open=True)] = 3.0


@dataclass
class BowFeature:
    """``conf/feature/bow.yaml``; its vocabulary is ``bow_vocab.*`` (checked as a model)."""

    _target_: str
    vocabulary: BowVocabModel


@dataclass
class PlaceNetFeature:
    """``conf/feature/place_net.yaml``; its network is ``place_net.*`` (checked as a model)."""

    _target_: str
    model: PlaceNetModel


@dataclass
class NoArguments:
    """A proposal method, fusion rule or pooling of the package: no keys besides ``_target_``."""

    _target_: str


@dataclass
class DenseProposals:
    """``conf/proposal/dense.yaml``: one stride per window size, fractions of the image side."""

    _target_: str
    sizes: Annotated[list[Annotated[float, Min(0, open=True), Max(1)]], Len(1)]
    strides: Annotated[list[Annotated[float, Min(0, open=True), Max(1)]], Len(1)]

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        if len(node["sizes"]) != len(node["strides"]):
            raise ConfigError(
                f"{key}.strides: need one stride per size, got {len(node['strides'])} strides for "
                f"{len(node['sizes'])} sizes"
            )


@dataclass
class RegionProposals:
    """``conf/proposal/regions.yaml``."""

    _target_: str
    top_k: NonNegativeInt
    delta: PositiveInt
    min_area: Annotated[float, Min(0), Max(1)]
    max_area: Annotated[float, Min(0, open=True), Max(1)]
    max_aspect: Annotated[float, Min(1)]
    nms_iou: Annotated[float, Min(0), Max(1)]
    ring: Annotated[float, Min(0, open=True)]
    colour: bool


@dataclass
class RRFFusion:
    """``conf/fusion/rrf.yaml``."""

    _target_: str
    k: Weight = 60.0


@dataclass
class CellCueFusion:
    """``conf/fusion/*_cells.yaml``."""

    _target_: str
    base: Annotated[Any, Custom(_component)]
    weight: Weight = 1.0


@dataclass
class ScoreWeightedPooling:
    """``conf/pooling/score_weighted.yaml``."""

    _target_: str
    temperature: Annotated[float, Min(0, open=True)] = 0.1


BY_TARGET: dict[str, type] = {
    "lcdicd_zoo.models.generic_ae.trainable.GenericAETrainable": GenericAEModel,
    "lcdicd_zoo.models.ae_baseline.trainable.AEBaselineTrainable": AEBaselineModel,
    "lcdicd_zoo.models.lcdicd.detector.LCDICDDetector": LCDICDMethod,
    "lcdicd_zoo.models.ae_baseline.detector.AEBaselineDetector": AEBaselineMethod,
    "lcdicd_zoo.models.sanity.detector.RandomDetector": RandomMethod,
    "lcdicd_zoo.models.sanity.detector.OracleDetector": OracleMethod,
    "lcdicd_zoo.features.thumbnail.ThumbnailFeature": ThumbnailFeature,
    "lcdicd_zoo.features.generic_ae.GenericAEFeature": GenericAEFeature,
    "lcdicd_zoo.models.bow.trainable.BowVocabTrainable": BowVocabModel,
    "lcdicd_zoo.features.bow.BowFeature": BowFeature,
    "lcdicd_zoo.models.place_net.trainable.PlaceNetTrainable": PlaceNetModel,
    "lcdicd_zoo.features.place_net.PlaceNetFeature": PlaceNetFeature,
    "lcdicd_zoo.features.hog.HOGFeature": HOGFeature,
    "lcdicd_zoo.features.colour_hist.ColourHistogram": ColourHistogram,
    "lcdicd_zoo.features.torchvision_backbone.TorchvisionBackbone": TorchvisionFeature,
    "lcdicd_zoo.proposals.grid.Grid5Proposals": NoArguments,
    "lcdicd_zoo.proposals.grid.FullImageProposals": NoArguments,
    "lcdicd_zoo.proposals.dense.DenseProposals": DenseProposals,
    "lcdicd_zoo.proposals.regions.RegionProposals": RegionProposals,
    "lcdicd_zoo.proposals.gt.GTProposals": NoArguments,
    "lcdicd_zoo.models.proposal_net.trainable.ProposalNetTrainable": ProposalNetModel,
    "lcdicd_zoo.proposals.detector.DetectorProposals": DetectorProposals,
    "lcdicd_zoo.fusion.rank_fusion.HarmonicFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.ArithmeticFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.GeometricFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.MinFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.MaxFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.MedianFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.RRFFusion": RRFFusion,
    "lcdicd_zoo.fusion.rank_fusion.ISRFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.BordaFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.CombSUMFusion": NoArguments,
    "lcdicd_zoo.fusion.rank_fusion.CombMNZFusion": NoArguments,
    "lcdicd_zoo.retrieval.reference_parts.ReferenceParts": ReferencePartsConfig,
    "lcdicd_zoo.fusion.pixel_cue.CellCueFusion": CellCueFusion,
    "lcdicd_zoo.fusion.pooling.MinPooling": NoArguments,
    "lcdicd_zoo.fusion.pooling.MeanPooling": NoArguments,
    "lcdicd_zoo.fusion.pooling.ScoreWeightedPooling": ScoreWeightedPooling,
    "lcdicd_zoo.fusion.pooling.Top1Pooling": NoArguments,
}


#: components without a schema that are cheap to build and have no side effects: built up front
BUILT = (
    "lcdicd_zoo.retrieval.index.DenseIndex",
    "lcdicd_zoo.retrieval.index.ExactIndex",
    "lcdicd_zoo.retrieval.index.FaissIndex",
    "lcdicd_zoo.data.convert.pairs.PairsConverter",
    "lcdicd_zoo.data.convert.vl_cmu_cd.VLCMUCDConverter",
    "lcdicd_zoo.data.convert.pcd.PCDConverter",
    "lcdicd_zoo.data.convert.changesim.ChangeSimConverter",
    "lcdicd_zoo.data.convert.nclt.NCLTConverter",
)


def check_component(node: Any, key: str) -> None:
    """Check a component node by its ``_target_`` (a node of a user's own class passes unchecked)."""
    if not isinstance(node, dict) or "_target_" not in node:
        raise ConfigError(f"{key}: expected a component config with a _target_, got {node!r}")
    target = str(node["_target_"])
    schema = BY_TARGET.get(target)
    if schema is not None:
        check(schema, node, key)
    elif target in BUILT:
        check_built(node, key)
    else:  # a shipped component without a schema, or a user's own: its signature's keys
        check_keys(node, key, must_import=target.startswith("lcdicd_zoo."))
