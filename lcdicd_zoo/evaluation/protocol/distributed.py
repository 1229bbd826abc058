"""Prediction through Lightning: queries sharded over ``trainer.devices`` processes (``strategy=ddp``),
answers gathered on rank 0, which alone runs the protocol (docs/architecture.md §7).

Each process runs the eval command (Lightning's DDP launcher starts the others from the same command
line), prepares its methods, and predicts the queries of its shard (``DistributedSampler`` order:
query ``i`` goes to rank ``i mod N``, a shard stays in time order for the sequential protocol). Every
answer is deterministic per query, so the gathered set equals one process's.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import lightning as L
import torch
import torch.distributed as dist
from torch.utils.data import DataLoader

from lcdicd_zoo.detector import ChangeDetector
from lcdicd_zoo.evaluation.protocol.engine import Answer


class _Predict(L.LightningModule):
    """Calls ``one(query id)`` per batch element; nothing trained."""

    def __init__(self, one: Callable[[int], Answer]) -> None:
        super().__init__()
        self.one = one
        self.unused = torch.nn.Parameter(torch.zeros(1))  # DDP refuses to wrap a module without parameters

    def predict_step(self, batch: list[int], batch_idx: int) -> list[Answer]:
        return [self.one(int(q)) for q in batch]


def lightning_predictor(trainer_cfg: Mapping[str, Any]) -> Callable[..., Iterable[Answer] | None]:
    """A :data:`~lcdicd_zoo.evaluation.protocol.engine.Predictor` that runs ``trainer.predict`` with the given
    Trainer settings (``accelerator``, ``devices``, ``strategy``); None on ranks other than 0."""

    def predict(
        detector: ChangeDetector, queries: Sequence[int], one: Callable[[int], Answer]
    ) -> Iterable[Answer] | None:
        trainer = L.Trainer(
            accelerator=trainer_cfg.get("accelerator", "cpu"),
            devices=trainer_cfg.get("devices", 1),
            strategy=trainer_cfg.get("strategy", "auto"),
            logger=False,
            enable_checkpointing=False,
            enable_progress_bar=False,
            enable_model_summary=False,
            use_distributed_sampler=True,
        )
        loader = DataLoader(list(queries), batch_size=1, collate_fn=list, shuffle=False)
        with torch.no_grad():
            batches = trainer.predict(_Predict(one), loader) or []
        local = [a for batch in batches for a in batch]
        if dist.is_available() and dist.is_initialized() and dist.get_world_size() > 1:
            gathered: list[list[Answer] | None] = [None] * dist.get_world_size()
            dist.all_gather_object(gathered, local)
            if dist.get_rank() != 0:
                return None
            local = [a for part in gathered for a in part or []]
        by_id = {a.qid: a for a in local}  # the sampler pads shards with repeats: one answer per query
        return [by_id[q] for q in queries]

    return predict
