"""Exported autoencoder weights: the plain network's state dict and constructor arguments, no pickled code."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch

from lcdicd_zoo.models.exported import load_network_file
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder


def export_weights(net: ConvAutoencoder, path: Path, extra: dict | None = None) -> Path:
    """Save ``net`` (state dict + ``net.init_args``); :func:`load_network` reads it with ``weights_only``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {"network": _plain(net.init_args), "state_dict": net.state_dict(), "extra": _plain(extra or {})}
    torch.save(payload, path)
    return path


def load_network(path: Path, map_location: str = "cpu") -> ConvAutoencoder:
    """The :class:`ConvAutoencoder` saved by :func:`export_weights` (weights_only: no code is unpickled)."""
    return load_network_file(ConvAutoencoder, path, map_location)


def _plain(value: Any) -> Any:
    """Lists/tuples/dicts of primitives only, so the payload stays weights_only-loadable."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, Sequence) and not isinstance(value, str):
        return [_plain(v) for v in value]
    return value
