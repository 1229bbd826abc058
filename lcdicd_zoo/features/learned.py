"""What the learned extractors (``generic_ae``, ``place_net``, ``bow``) share: weights via the run context.

Each holds its trainable (``model:`` in its YAML, ``vocabulary:`` for bow; typed
:class:`~lcdicd_zoo.context.LearnedWeights`); ``prepare`` asks the context for the trained folder (the
given ``checkpoint``, the model cache, or a fit now unless ``eval.train_missing=false``), loads it,
checks it against the config and records the weights file's hash, which ``fingerprint`` keys the map
features on.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lcdicd_zoo.context import LearnedWeights, RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.store.digest import file_digest


class LearnedFeature(FeatureExtractor):
    """A :class:`FeatureExtractor` whose weights ``model`` fits; subclasses say what to do with them."""

    def __init__(self, model: LearnedWeights) -> None:
        super().__init__()
        self.model = model
        self.weights_digest: str | None = None

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        folder = context.weights(self.model, bench)
        loaded = self.model.load(folder)
        self.weights_digest = file_digest(self.model.weights_file(folder))
        self.use(loaded, folder, context)

    def use(self, loaded: Any, folder: Path, context: RunContext) -> None:
        """Keep what ``model.load(folder)`` gave; raise a UserError if it does not match the config."""
        raise NotImplementedError

    def settings(self) -> dict[str, Any]:
        """The extractor's own settings that change its output, besides the weights."""
        return {}

    def fingerprint(self) -> dict[str, Any]:
        if self.weights_digest is None:
            raise RuntimeError("prepare() first: the fingerprint includes the weights")
        return {"model": self.model.name, "weights": self.weights_digest, **self.settings()}


class LearnedNetworkFeature(LearnedFeature):
    """A learned extractor that is one network with ``input_size`` and ``dim_attr`` (its vector length)."""

    dim_attr = "dim"  # the loaded network's attribute that holds its output length

    def __init__(self, model: LearnedWeights) -> None:
        super().__init__(model)
        self.net: Any = None

    def use(self, loaded: Any, folder: Path, context: RunContext) -> None:
        self.net = loaded.to(context.device)
        dim = getattr(self.net, self.dim_attr)
        if self.net.input_size != self.input_size or dim != self.dim:
            raise UserError(
                f"{folder}: network does not match {self.model.name}.module.net in the config (trained "
                f"at input_size {list(self.net.input_size)}, dim {dim}; the config: "
                f"{list(self.input_size)}, {self.dim})"
            )

    def loaded_net(self) -> Any:
        """The prepared network (RuntimeError before ``prepare``)."""
        if self.net is None:
            raise RuntimeError("prepare() first: no weights loaded")
        return self.net
