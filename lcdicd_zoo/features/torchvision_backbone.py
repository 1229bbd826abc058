"""``feature=torchvision``: a torchvision classification backbone cut at one layer, with local weights.

Nothing is downloaded unless asked for. ``weights`` is

- a path to a state dict saved with ``torch.save(model.state_dict(), path)`` (or a checkpoint holding
  one under ``state_dict``), loaded with ``weights_only=True`` and strict keys: the intended use;
- ``random``: the architecture's seeded random initialisation (a control, not a pretrained model);
- a torchvision weights name (``DEFAULT``, ``IMAGENET1K_V1``, ...): torchvision's own file, read from
  the torch hub cache (``$TORCH_HOME/hub/checkpoints``) or downloaded there; without internet this
  stops with a message saying where to put the file instead.

``feature_map(images)``: the ImageNet-standardised images at their own size through the network up
to ``layer`` — (B, C, h, w); ``layer=last`` is the last child before the network's pooling and
classifier (``layer4`` of a ResNet, ``features`` of VGG, MobileNet and EfficientNet). ``forward(crops)``:
the crops (resized by the caller to ``input_size``) through the same layers, pooled over the locations
and L2-normalised (``normalize``) — (B, C). ``pool=gem`` (the default): generalised mean
``(mean_loc max(x, eps)^p)^(1/p)`` (Radenović et al. 2018, fixed ``p``; ``p = 1`` is the mean of the
clamped map, ``p → ∞`` the max), the image-retrieval standard, which weights a channel's strongest
responses; ``pool=avg``: the plain global average (the classifier's own pooling, the former behaviour).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import torch
import torch.nn.functional as F
from torch import nn

from lcdicd_zoo.errors import ConfigError, UserError, load_refusal
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.markers import Positive, Size
from lcdicd_zoo.store.digest import file_digest

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def read_state_dict(path: Path, what: str) -> dict[str, torch.Tensor]:
    """The state dict in ``path`` (saved with ``torch.save``, bare or under ``state_dict``), read with
    ``weights_only=True``; a missing, unreadable or non-dict file is a :class:`UserError` starting with
    ``what`` (e.g. ``feature.weights=<path>``)."""
    if not path.is_file():
        raise UserError(f"{what}: no such file (a state dict saved with torch.save)")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable file is the user's to fix
        raise UserError(f"{what}: not a readable torch state dict ({load_refusal(exc)})") from None
    if isinstance(payload, dict) and isinstance(payload.get("state_dict"), dict):
        payload = payload["state_dict"]
    if not isinstance(payload, dict):
        raise UserError(f"{what}: holds a {type(payload).__name__}, not a state dict")
    return payload


def torchvision_weights(arch: str, name: str, key: str = "feature.weights") -> dict[str, torch.Tensor]:
    """torchvision's named weights of ``arch`` (hub cache, else a download); a clear error offline
    naming the config ``key``."""
    import torchvision

    try:
        enum = torchvision.models.get_model_weights(arch)
        weights = enum[name] if name != "DEFAULT" else enum.DEFAULT
    except (KeyError, ValueError) as exc:
        raise ConfigError(f"{key}={name}: not a torchvision weights name of {arch} ({exc})") from None
    hub = Path(torch.hub.get_dir()) / "checkpoints" / Path(weights.url).name
    try:
        return weights.get_state_dict(progress=False, check_hash=True)
    except OSError as exc:  # URLError, socket errors, a read-only cache
        raise UserError(
            f"{key}={name}: torchvision could not download {weights.url} ({exc}). Without "
            f"internet, copy that file to {hub} (the torch hub cache), or pass "
            f"{key}=/path/to/state_dict.pth"
        ) from None


#: child modules that start a classification head: ``layer=last`` stops before the first of them
HEAD = ("avgpool", "fc", "classifier")


def last_layer(model: nn.Module) -> str:
    """The last top-level child before the pooling / classifier head (``layer=last``)."""
    names = [name for name, _ in model.named_children()]
    body = names[: min([names.index(h) for h in HEAD if h in names], default=len(names))]
    if not body:
        raise ConfigError(f"feature.layer=last: no child module before the head in {names}")
    return body[-1]


def build_body(arch: str, layer: str) -> tuple[nn.Module, str]:
    """The torchvision model ``arch`` (random initialisation) and the child module ``layer`` it is cut
    after (``last``: resolved by :func:`last_layer`)."""
    import torchvision

    try:
        model = torchvision.models.get_model(arch, weights=None)
    except ValueError as exc:
        raise ConfigError(f"feature.arch={arch}: {exc}") from None
    children = dict(model.named_children())
    if layer == "last":
        layer = last_layer(model)
    if layer not in children:
        raise ConfigError(f"feature.layer={layer}: {arch} has the child modules {list(children)}")
    return model, layer


def gem(x: torch.Tensor, p: float, eps: float = 1e-6) -> torch.Tensor:
    """(B, C, h, w) -> (B, C): ``(mean over h, w of max(x, eps)^p)^(1/p)``."""
    return x.clamp(min=eps).pow(p).mean(dim=(2, 3)).pow(1.0 / p)


class TorchvisionBackbone(FeatureExtractor):
    """A torchvision backbone up to ``layer`` (a top-level child, e.g. ``layer2`` of a ResNet)."""

    def __init__(
        self,
        arch: str = "resnet18",
        weights: str = "random",
        layer: str = "layer2",
        size: Size = (224, 224),
        normalize: bool = True,
        seed: int = 0,
        pool: Literal["gem", "avg"] = "gem",
        p: Positive = 3.0,  # the GeM exponent
    ) -> None:
        super().__init__()
        self.arch, self.normalize, self.seed = str(arch), bool(normalize), int(seed)
        if pool not in ("gem", "avg"):
            raise ConfigError(f"feature.pool={pool}: expected gem or avg")
        if not float(p) > 0:
            raise ConfigError(f"feature.p={p}: the GeM exponent must be > 0")
        self.pool, self.p = str(pool), float(p)
        self.input_size = (int(size[0]), int(size[1]))
        self.weights = str(weights)
        with torch.random.fork_rng():
            torch.manual_seed(self.seed)
            model, self.layer = build_body(self.arch, str(layer))
        if self.weights == "random":
            self.weights_id = f"random:{self.seed}"
        elif Path(self.weights).suffix or "/" in self.weights:
            path = Path(self.weights).expanduser()
            state = read_state_dict(path, f"feature.weights={path}")
            try:
                model.load_state_dict(state, strict=True)
            except RuntimeError as exc:
                raise UserError(
                    f"feature.weights={path}: does not fit {self.arch}: {str(exc)[:300]}"
                ) from None
            self.weights_id = f"file:{file_digest(path)}"
        else:
            model.load_state_dict(torchvision_weights(self.arch, self.weights), strict=True)
            self.weights_id = f"torchvision:{self.weights}"
        layers = []
        for name, child in model.named_children():
            layers.append(child)
            if name == self.layer:
                break
        self.body = nn.Sequential(*layers).eval()
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).reshape(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor(IMAGENET_STD).reshape(1, 3, 1, 1))
        with torch.no_grad():
            self.dim = int(self.body(torch.zeros(1, 3, 64, 64)).shape[1])

    def fingerprint(self) -> dict[str, Any]:
        return {
            "name": "torchvision",
            "arch": self.arch,
            "layer": self.layer,
            "weights": self.weights_id,
            "size": list(self.input_size),
            "normalize": self.normalize,
            "pool": self.pool if self.pool == "avg" else f"gem:{self.p:g}",
        }

    @torch.no_grad()
    def feature_map(self, images: torch.Tensor) -> torch.Tensor:
        return self.body((images - self.mean) / self.std)

    @torch.no_grad()
    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        fmap = self.feature_map(crops)
        v = gem(fmap, self.p) if self.pool == "gem" else fmap.mean(dim=(2, 3))
        return F.normalize(v, dim=1) if self.normalize else v
