"""Reading a trained network's weights file: ``{"network": init args, "state_dict": ...}``."""

from __future__ import annotations

from pathlib import Path
from typing import TypeVar

import torch

from lcdicd_zoo.errors import UserError, load_refusal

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
