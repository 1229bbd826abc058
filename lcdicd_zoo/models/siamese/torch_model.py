"""The siamese change-detection networks, plain ``nn.Module`` s (usable and exportable without Lightning).

Each maps a pair ``(reference, query)`` of ``(B, 3, H, W)`` images in [0, 1] to ``(B, 1, H, W)`` change
logits in the query's pixels (sigmoid = the probability that a pixel changed). Both streams share one
encoder (the weights are tied: a siamese network).

- :class:`FCSiam`: Daudt, Le Saux and Boulch, "Fully convolutional siamese networks for change
  detection" (ICIP 2018), the U-Net shapes of their code: encoder stages of 2, 2, 3, 3 3x3 convolutions
  (16, 32, 64, 128 channels; batch norm, ReLU, dropout 0.2) each followed by 2x2 max pooling; a decoder
  of 3x3 transposed convolutions (stride 2) and the mirrored stages, fed at each scale by the two
  streams' skip features. ``fusion=diff`` (FC-Siam-diff) feeds ``|e_ref - e_query|``, ``fusion=conc``
  (FC-Siam-conc) both skip features concatenated; the decoder starts from the query stream's deepest
  pooled map. Any input size: an upsampled map is padded (replicate) to its skip's size, as theirs is.
- :class:`SiameseResNet`: a torchvision ResNet-18 cut after ``layer<stage>``, its stem's and each
  stage's features fused per scale (``diff``: ``|a - b|``; ``conc``: concatenated), a light decoder
  (per scale: bilinear 2x upsampling, the fused skip concatenated, one 3x3 conv, batch norm, ReLU) and
  a 1x1 convolution on the map upsampled to the input size.
"""

from __future__ import annotations

import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import torch
import torch.nn.functional as F
from torch import nn

from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.markers import ChannelList, Channels, Fraction, Len, Min

Fusion = Literal["diff", "conc"]
FUSIONS = typing.get_args(Fusion)
#: ImageNet statistics: what a torchvision backbone's weights expect
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def _check_pair(reference: torch.Tensor, query: torch.Tensor) -> None:
    if reference.dim() != 4 or reference.shape[1] != 3 or reference.shape != query.shape:
        raise ValueError(
            f"expected two (B, 3, H, W) images of one shape: {tuple(reference.shape)}, {tuple(query.shape)}"
        )


def _fuse(a: torch.Tensor, b: torch.Tensor, fusion: str) -> torch.Tensor:
    return (a - b).abs() if fusion == "diff" else torch.cat([a, b], dim=1)


def _conv_block(cin: int, cout: int, dropout: float, last: bool = False) -> list[nn.Module]:
    """3x3 conv (+ batch norm, ReLU, dropout unless ``last``)."""
    if last:
        return [nn.Conv2d(cin, cout, 3, padding=1)]
    return [
        nn.Conv2d(cin, cout, 3, padding=1),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
        nn.Dropout2d(dropout),
    ]


class FCSiam(nn.Module):
    """FC-Siam-diff (``fusion="diff"``) or FC-Siam-conc (``fusion="conc"``)."""

    @staticmethod
    def check_settings(settings: Mapping[str, Any], key: str) -> None:
        """Preflight: one depth per stage."""
        if len(settings["channels"]) != len(settings["depths"]):
            raise ConfigError(
                f"{key}.depths: one per stage of channels, got {len(settings['depths'])} depths for "
                f"{len(settings['channels'])} stages"
            )

    def __init__(
        self,
        fusion: Fusion = "diff",
        channels: ChannelList = (16, 32, 64, 128),
        depths: Annotated[Sequence[Annotated[int, Min(2)]], Len(1)] = (2, 2, 3, 3),  # convs per stage
        dropout: Fraction = 0.2,
    ) -> None:
        super().__init__()
        if fusion not in FUSIONS:
            raise ValueError(f"fusion must be one of {FUSIONS}, got {fusion!r}")
        if len(channels) != len(depths) or not channels or min(depths) < 2:
            raise ValueError(f"channels {list(channels)} and depths {list(depths)}: one depth >= 2 per stage")
        self.fusion = fusion
        chans, deps = [int(c) for c in channels], [int(d) for d in depths]
        self.encoder = nn.ModuleList()
        prev = 3
        for c, d in zip(chans, deps, strict=True):
            layers: list[nn.Module] = []
            for i in range(d):
                layers += _conv_block(prev if i == 0 else c, c, dropout)
            self.encoder.append(nn.Sequential(*layers))
            prev = c
        skip_factor = 1 if fusion == "diff" else 2
        self.up = nn.ModuleList()
        self.decoder = nn.ModuleList()
        # decoder stage s mirrors encoder stage s, from the deepest: in = upsampled + fused skip
        for s in reversed(range(len(chans))):
            c, d = chans[s], deps[s]
            out = chans[s - 1] if s > 0 else 1
            self.up.append(nn.ConvTranspose2d(prev, prev, 3, stride=2, padding=1, output_padding=1))
            layers = []
            cin = prev + skip_factor * c
            for i in range(d):
                is_last = i == d - 1
                cout = out if is_last else c
                layers += _conv_block(cin, cout, dropout, last=is_last and s == 0)
                cin = cout
            self.decoder.append(nn.Sequential(*layers))
            prev = out

    def _encode(self, x: torch.Tensor) -> tuple[list[torch.Tensor], torch.Tensor]:
        skips = []
        for stage in self.encoder:
            x = stage(x)
            skips.append(x)
            x = F.max_pool2d(x, 2)
        return skips, x

    def forward(self, reference: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
        """(B, 3, H, W) x 2 in [0, 1] -> (B, 1, H, W) change logits in the query's pixels."""
        _check_pair(reference, query)
        skips_r, _ = self._encode(reference - 0.5)  # centred: the network sees contrast, not a level
        skips_q, x = self._encode(query - 0.5)
        for up, stage, s_r, s_q in zip(
            self.up, self.decoder, reversed(skips_r), reversed(skips_q), strict=True
        ):
            x = up(x)
            dh, dw = s_q.shape[-2] - x.shape[-2], s_q.shape[-1] - x.shape[-1]
            x = F.pad(x, (0, dw, 0, dh), mode="replicate")  # odd sizes: pooling floored
            x = stage(torch.cat([x, _fuse(s_r, s_q, self.fusion)], dim=1))
        return x


def weights_path(weights: str) -> Path | None:
    """The local file ``weights`` names (a path: holds ``/`` or ends in .pt / .pth), else None."""
    return Path(weights).expanduser() if "/" in weights or weights.endswith((".pt", ".pth")) else None


def resnet18_trunk(weights: str) -> nn.Module:
    """torchvision's ResNet-18 with ``weights``: ``random`` (its seeded initialisation), a local state
    dict (``torch.save(model.state_dict(), path)``; its ``fc.*`` ignored) or a torchvision weights name
    (``DEFAULT``, ``IMAGENET1K_V1``: the hub cache, else a download; offline, a one-line error)."""
    import torchvision

    from lcdicd_zoo.features.torchvision_backbone import read_state_dict, torchvision_weights

    net = torchvision.models.resnet18(weights=None)
    if weights == "random":
        return net
    key = "module.net.weights"
    if (path := weights_path(weights)) is not None:
        state = read_state_dict(path, f"{key}={weights}")
    else:
        state = torchvision_weights("resnet18", weights, key=key)
    state = {k: v for k, v in state.items() if not k.startswith("fc.")}
    missing, unexpected = net.load_state_dict(state, strict=False)
    if unexpected or [k for k in missing if not k.startswith("fc.")]:
        raise UserError(
            f"{key}={weights}: not a resnet18 state dict (missing {missing[:3]}, unexpected {unexpected[:3]})"
        )
    return net


class SiameseResNet(nn.Module):
    """A shared ResNet-18 encoder cut after ``layer<stage>`` (1-4), per-scale fusion, a light decoder.

    ``weights`` initialise the ResNet-18 (:func:`resnet18_trunk`); a trained file's weights replace them.
    """

    def __init__(
        self,
        fusion: Fusion = "diff",
        stage: Literal[1, 2, 3, 4] = 3,  # cut after layer<stage>
        decoder_channels: Channels = 64,
        weights: str = "random",
    ) -> None:
        super().__init__()
        if fusion not in FUSIONS:
            raise ValueError(f"fusion must be one of {FUSIONS}, got {fusion!r}")
        if stage not in (1, 2, 3, 4):
            raise ValueError(f"stage must be 1, 2, 3 or 4 (cut after layer<stage>), got {stage!r}")
        self.fusion = fusion
        trunk = resnet18_trunk(str(weights))
        self.stem = nn.Sequential(trunk.conv1, trunk.bn1, trunk.relu)  # /2, 64 channels
        self.pool = trunk.maxpool
        self.stages = nn.ModuleList([getattr(trunk, f"layer{i}") for i in range(1, stage + 1)])
        widths = [64] + [64 * 2 ** (i - 1) for i in range(1, stage + 1)]  # stem, layer1 .. layer<stage>
        k = 1 if fusion == "diff" else 2
        self.decoder = nn.ModuleList()
        prev = k * widths[-1]
        for w in reversed(widths[:-1]):
            self.decoder.append(
                nn.Sequential(
                    nn.Conv2d(prev + k * w, decoder_channels, 3, padding=1, bias=False),
                    nn.BatchNorm2d(decoder_channels),
                    nn.ReLU(inplace=True),
                )
            )
            prev = decoder_channels
        self.head = nn.Conv2d(prev, 1, 1)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1), persistent=False)

    def _encode(self, x: torch.Tensor) -> list[torch.Tensor]:
        x = self.stem((x - self.mean) / self.std)
        feats = [x]
        x = self.pool(x)
        for stage in self.stages:
            x = stage(x)
            feats.append(x)
        return feats

    def forward(self, reference: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
        """(B, 3, H, W) x 2 in [0, 1] -> (B, 1, H, W) change logits in the query's pixels."""
        _check_pair(reference, query)
        fused = [
            _fuse(a, b, self.fusion)
            for a, b in zip(self._encode(reference), self._encode(query), strict=True)
        ]
        x = fused[-1]
        for stage, skip in zip(self.decoder, reversed(fused[:-1]), strict=True):
            x = F.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)
            x = stage(torch.cat([x, skip], dim=1))
        x = F.interpolate(x, size=query.shape[-2:], mode="bilinear", align_corners=False)
        return self.head(x)


def resize(images: torch.Tensor, size: Sequence[int]) -> torch.Tensor:
    """(B, C, H, W) -> (B, C, h, w), bilinear (half-pixel centres, no antialiasing: at a factor of 2 it
    is the 2 x 2 mean). The one resize of training, prediction and the ONNX graph."""
    return F.interpolate(images, size=(int(size[0]), int(size[1])), mode="bilinear", align_corners=False)


def change_probability(
    net: nn.Module, reference: torch.Tensor, query: torch.Tensor, input_size: Sequence[int]
) -> torch.Tensor:
    """(B, 3, H, W) x 2 in [0, 1] -> (B, 1, H, W): both images resized to ``input_size``, the network's
    logits resized back to the query's size, then the sigmoid."""
    logits = net(resize(reference, input_size), resize(query, input_size))
    return torch.sigmoid(resize(logits, query.shape[-2:]))


class PairGraph(nn.Module):
    """The ONNX graph's module: two RGB uint8 ``(H, W, 3)`` images -> the ``(H, W)`` change probability
    of the query against the reference (:func:`change_probability` inside)."""

    def __init__(self, net: nn.Module, input_size: Sequence[int]) -> None:
        super().__init__()
        self.net, self.input_size = net, (int(input_size[0]), int(input_size[1]))

    def forward(self, reference: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
        ref, qry = (x.permute(2, 0, 1)[None].float() / 255.0 for x in (reference, query))
        return change_probability(self.net, ref, qry, self.input_size)[0, 0]
