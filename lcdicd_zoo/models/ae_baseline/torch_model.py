"""k autoencoders, one per k-means cluster of the map, as a plain ``nn.Module`` (paper §"Comparing Methods").

The LoC of a pixel is the L2 norm over colour channels between the (resized) query and its
reconstruction by the AE of the selected cluster.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import nn

from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder


class ClusteredAutoencoders(nn.Module):
    def __init__(self, models: Sequence[ConvAutoencoder]) -> None:
        super().__init__()
        if not models:
            raise ValueError("ClusteredAutoencoders needs at least one autoencoder")
        sizes = {m.input_size for m in models}
        if len(sizes) != 1:
            raise ValueError(f"all autoencoders must share one input size, got {sorted(sizes)}")
        self.models = nn.ModuleList(models)
        self.input_size = next(iter(sizes))

    def __len__(self) -> int:
        return len(self.models)

    def reconstruct(self, x: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
        """(B, 3, h, w) images and (B,) AE indices -> (B, 3, h, w) reconstructions."""
        index = torch.as_tensor(index, device=x.device).reshape(-1)
        if index.numel() != x.shape[0]:
            raise ValueError(f"{index.numel()} AE indices for a batch of {x.shape[0]}")
        if int(index.min()) < 0 or int(index.max()) >= len(self.models):
            raise ValueError(f"AE index out of range [0, {len(self.models)}): {index.tolist()}")
        out = torch.empty_like(x)
        for i in index.unique().tolist():  # one pass per AE present in the batch (at most k), not per image
            sel = index == i
            out[sel] = self.models[i](x[sel]).reconstruction
        return out

    def forward(self, x: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
        """(B, h, w) reconstruction error: L2 norm over channels of ``x - AE_index(x)``."""
        return torch.linalg.vector_norm(x - self.reconstruct(x, index), dim=1)

    @torch.no_grad()
    def loc(self, image: torch.Tensor, index: int) -> torch.Tensor:
        """(3, H, W) query in [0, 1] -> (H, W) LoC: the error at the AE size, resized back bilinearly."""
        h, w = image.shape[-2:]
        small = F.interpolate(image[None], size=self.input_size, mode="area")
        err = self(small, torch.tensor([index], device=small.device))  # (1, h', w')
        return F.interpolate(err[None], size=(h, w), mode="bilinear", align_corners=False)[0, 0]
