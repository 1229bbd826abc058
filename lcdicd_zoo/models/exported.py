"""What the trainables that export one network file share: where the file is, how it loads, its graph.

A fit writes the network to ``WEIGHTS`` and names it in the entry's manifest (``"weights"``);
:meth:`ExportedNetwork.weights_file` finds it in a cache entry or a given ``checkpoint`` folder. The
file holds either the network's constructor arguments and state dict (:class:`SavedNetwork`,
:func:`load_network_file`) or a state dict of the network the config builds (:class:`StateDictNetwork`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, TypeVar

import torch
from torch import nn

from lcdicd_zoo.errors import UserError, load_refusal
from lcdicd_zoo.export import ExportSamples, OnnxGraph, feature_graph
from lcdicd_zoo.store import read_manifest

WEIGHTS = "model.pt"

Net = TypeVar("Net", bound=torch.nn.Module)


def load_network_file(cls: type[Net], path: Path, map_location: str = "cpu") -> Net:
    """``cls(**payload["network"])`` with ``payload["state_dict"]`` loaded, in eval mode; the file is
    read with ``weights_only=True`` (no code is unpickled). A missing or unreadable file, or one that
    does not build ``cls``, is a one-line :class:`UserError` naming the file."""
    if not Path(path).is_file():
        raise UserError(f"{path}: no trained weights there")
    try:
        payload = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:  # noqa: BLE001 - a pickle of code, a truncated file: the same refusal
        raise UserError(f"{path}: not a readable weights file ({load_refusal(exc)})") from None
    try:
        net = cls(**payload["network"])
        net.load_state_dict(payload["state_dict"])
    except Exception as exc:  # noqa: BLE001 - any unreadable file is the same user-facing fault
        raise UserError(f"{path}: not a readable weights file ({type(exc).__name__}: {exc})") from exc
    return net.eval()


class ExportedNetwork:
    """A trainable whose fit exports one network file."""

    @staticmethod
    def weights_file(folder: Path) -> Path:
        """The weights file exported into ``folder`` (a cache entry or a given ``checkpoint``)."""
        return Path(folder) / (read_manifest(Path(folder)) or {}).get("weights", WEIGHTS)


class SavedNetwork(ExportedNetwork):
    """The file holds ``network``'s constructor arguments and state dict."""

    network: ClassVar[type[nn.Module]]

    @classmethod
    def load(cls, folder: Path, map_location: str = "cpu") -> Any:
        return load_network_file(cls.network, cls.weights_file(folder), map_location)


class StateDictNetwork(ExportedNetwork):
    """The file holds a state dict of the network this config builds (``load_file``)."""

    def load_file(self, path: Path, what: str) -> nn.Module:
        raise NotImplementedError

    def load(self, folder: Path) -> nn.Module:
        """The trained network exported into ``folder``, in eval mode."""
        path = self.weights_file(folder)
        return self.load_file(path, str(path))


class FeatureNetwork(SavedNetwork):
    """A saved network that is a feature extractor: one ONNX graph, a decoded image and boxes in."""

    input_size: tuple[int, int]
    graph_name: ClassVar[str]  # the graph's file stem (``<graph_name>.onnx``)
    graph_steps: ClassVar[str]  # what the network does to each crop, for the graph's description

    @staticmethod
    def net_dim(net: Any) -> int:
        """The loaded network's feature length."""
        return int(net.dim)

    def graph_module(self, net: Any) -> nn.Module:
        """The module the graph holds (the network itself, or a wrapper that computes the feature)."""
        return net

    def onnx_graphs(self, folder: Path, samples: ExportSamples) -> list[OnnxGraph]:
        net = self.load(folder)
        return [
            feature_graph(
                self.graph_name,
                self.graph_module(net),
                self.input_size,
                samples,
                "image: RGB uint8 (H, W, 3); boxes: (n, 4) float XYXY pixel boxes (e.g. grid5's) -> "
                f"features (n, {self.net_dim(net)}): /255, each box cropped and resized to "
                f"{list(self.input_size)} by roi_align (aligned, adaptive sampling), {self.graph_steps}",
            )
        ]
