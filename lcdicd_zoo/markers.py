"""The words a component's constructor uses to state its settings (docs/architecture.md §3).

A shipped component states the type, range and choices of each setting once, on its constructor's
parameters: ``cell: PositiveInt = 8``, ``size: Size = (64, 64)``, ``norm: Literal["l1", "l2"] = "l2"``,
``clip: Annotated[float, Min(0, open=True)] = 0.2``. Preflight (``lcdicd_zoo.schema``) reads them from a
config node's ``_target_`` and refuses a wrong value in one line naming the key, before any work. A
rule between settings is a static method ``check_settings(node, key)`` on the component.

This module holds only the markers and the aliases built from them (no torch, no Hydra), so every
layer may import it; the checking itself is ``lcdicd_zoo.schema.types.check``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Annotated, Any


@dataclass(frozen=True)
class Min:
    """``value >= bound`` (``open=True``: ``>``)."""

    bound: float
    open: bool = False


@dataclass(frozen=True)
class Max:
    """``value <= bound`` (``open=True``: ``<``)."""

    bound: float
    open: bool = False


@dataclass(frozen=True)
class Limit:
    """``value <= bound``, a generous limit on a size a user types (against typos that would hang or run
    out of memory), left out of the type's words: ``eval.db_size: 20000000 is above the limit 10000000``."""

    bound: float


@dataclass(frozen=True)
class Len:
    """A list of ``min`` to ``max`` items."""

    min: int = 1
    max: int | None = None


@dataclass(frozen=True)
class Custom:
    """A check that walks the value itself: ``fn(value, key)`` raises ``ConfigError`` naming the key."""

    fn: Callable[[Any, str], None]


@dataclass(frozen=True)
class Rule:
    """Any other condition: ``fn(value)`` returns None when it holds, else the reason (a short phrase)."""

    fn: Callable[[Any], str | None]
    what: str = ""  # what a value must be, for the message ("an odd int")


@dataclass(frozen=True)
class Check:
    """A check preflight runs by name because it needs what this layer may not import: ``"optimizer"``
    (a ``_partial_`` optimiser, built on a dummy parameter), ``"scheduler"`` (null or a ``_partial_``
    scheduler), ``"built"`` (null or a ``_target_`` node that builds: a loss, a miner),
    ``"exported_model"`` (an exported folder or a benchmark to transfer from)."""

    name: str


def _odd(value: int) -> str | None:
    return None if value % 2 else "even"


# Generous upper bounds on the sizes a user types (README, "Command line": its **Errors.** paragraph):
# far above any run this package is sized for, low enough that a typo (an extra zero or three) is
# refused up front instead of hanging or running out of memory.
MAX_SIDE = 8192  # pixels: an image's, a crop's or a network input's side
MAX_CHANNELS = 4096  # a network layer's channels
MAX_DIM = 65536  # a feature vector's length
MAX_COUNT = 10_000_000  # images, map entries, queries, hypotheses, training steps
MAX_BATCH = 65536  # images or classes per batch
MAX_EPOCHS = 100_000
MAX_CLUSTERS = 1000  # ae_baseline.k: one autoencoder is trained per cluster

PositiveInt = Annotated[int, Min(1)]
NonNegativeInt = Annotated[int, Min(0)]
OddInt = Annotated[int, Min(1), Rule(_odd, what="an odd positive int")]
Side = Annotated[int, Min(1), Limit(MAX_SIDE)]
Channels = Annotated[int, Min(1), Limit(MAX_CHANNELS)]
Dim = Annotated[int, Min(1), Limit(MAX_DIM)]
Count = Annotated[int, Min(1), Limit(MAX_COUNT)]
Batch = Annotated[int, Min(1), Limit(MAX_BATCH)]
Epochs = Annotated[int, Min(1), Limit(MAX_EPOCHS)]
Seed = Annotated[int, Min(0), Max(2**32 - 1)]
Size = Annotated[Sequence[Side], Len(2, 2)]  # (height, width) or (width, height): the component says
ChannelList = Annotated[Sequence[Channels], Len(1)]
Fraction = Annotated[float, Min(0), Max(1, open=True)]  # [0, 1): a share held out
Unit = Annotated[float, Min(0), Max(1)]  # [0, 1]: a probability, an IoU, a threshold
Weight = Annotated[float, Min(0)]
Positive = Annotated[float, Min(0, open=True)]
Checkpoint = Annotated[str, Check("exported_model")] | None
Optimizer = Annotated[Callable[..., Any], Check("optimizer")]
Scheduler = Annotated[Callable[..., Any] | None, Check("scheduler")]
Built = Annotated[Any, Check("built")]
#: a node the component builds itself (``_recursive_: false``): its keys are checked by their own ``_target_``
Node = Mapping[str, Any]
