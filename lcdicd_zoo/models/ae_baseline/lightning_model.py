"""``ClusteredAEBaseline``: the k trained AEs with their clustering, as one LightningModule for prediction.

Training fits one :class:`~lcdicd_zoo.models.generic_ae.lightning_model.GenericAE` per cluster (one
Lightning run each, driven by :func:`~lcdicd_zoo.models.ae_baseline.train.train_ae_baseline`);
this module loads all of them from the exported manifest and predicts LoC maps.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
import torch
import torch.nn.functional as F

from lcdicd_zoo.models.ae_baseline.torch_model import ClusteredAutoencoders
from lcdicd_zoo.models.artefacts import read_manifest
from lcdicd_zoo.models.generic_ae.lightning_model import load_network


class ClusteredAEBaseline(L.LightningModule):
    """``groups``: per training group (``all``, or a season), its centroids and AE indices."""

    def __init__(self, net: ClusteredAutoencoders, manifest: dict[str, Any]) -> None:
        super().__init__()
        self.net = net
        self.manifest = manifest
        self.groups = manifest["groups"]
        # image id -> AE index, over every group (a map image is in exactly one group)
        self.ae_of_image: dict[int, int] = {}
        for g in self.groups:
            for image_id, cluster in g["members"].items():
                self.ae_of_image[int(image_id)] = g["offset"] + int(cluster)
        self.centroids = {g["name"]: np.asarray(g["centroids"], dtype=np.float32) for g in self.groups}

    @classmethod
    def from_folder(cls, folder: Path, map_location: str = "cpu") -> ClusteredAEBaseline:
        manifest = read_manifest(folder)
        if manifest is None:
            raise FileNotFoundError(f"{folder}: no manifest.json (not an exported ae_baseline)")
        nets = [load_network(folder / w, map_location) for g in manifest["groups"] for w in g["weights"]]
        return cls(ClusteredAutoencoders(nets), manifest).eval()

    def ae_for_descriptor(self, descriptor: np.ndarray, group: str | None = None) -> int:
        """The AE of the nearest centroid, within ``group`` or over all groups."""
        best, best_d = -1, np.inf
        for g in self.groups:
            if group is not None and g["name"] != group:
                continue
            d = ((self.centroids[g["name"]] - descriptor[None, :]) ** 2).sum(axis=1)
            c = int(np.argmin(d))
            if d[c] < best_d:
                best, best_d = g["offset"] + c, float(d[c])
        if best < 0:
            raise KeyError(f"no training group {group!r}; groups: {[g['name'] for g in self.groups]}")
        return best

    @torch.no_grad()
    def loc(self, image: torch.Tensor, ae_index: int) -> torch.Tensor:
        """(3, H, W) query in [0, 1] -> (H, W) LoC: reconstruction error at the AE size, resized back."""
        h, w = image.shape[-2:]
        small = F.interpolate(image[None], size=self.net.input_size, mode="area")
        err = self.net(small, torch.tensor([ae_index], device=small.device))  # (1, h', w')
        return F.interpolate(err[None], size=(h, w), mode="bilinear", align_corners=False)[0, 0]

    def predict_step(self, batch: dict[str, Any], batch_idx: int = 0) -> torch.Tensor:
        """``batch["image"]`` (B, 3, h, w) at the AE size, ``batch["ae_index"]`` (B,) -> (B, h, w) errors."""
        return self.net(batch["image"], batch["ae_index"])
