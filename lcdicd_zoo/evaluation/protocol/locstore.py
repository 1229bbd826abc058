"""Holds one method's LoC maps between prediction and the passes that need them again, in bounded memory.

Maps are kept in memory (float32) up to ``memory_mb``; past that they are spilled to ``.npy`` files
in a temporary folder and read back on demand, so a paper-size benchmark never needs all its maps in
RAM. The running min / max of all scores is kept as they arrive (a label-free range for the pixel
metrics' histogram).
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import torch


class LocStore:
    def __init__(self, memory_mb: float = 1024.0, spill_dir: Path | None = None) -> None:
        self.budget = int(memory_mb * 2**20)
        self._spill_parent = spill_dir
        self._spill: Path | None = None
        self._mem: dict[int, torch.Tensor] = {}
        self._disk: dict[int, Path] = {}
        self._bytes = 0
        self.lo, self.hi = float("inf"), float("-inf")

    def put(self, query_id: int, loc: torch.Tensor) -> None:
        loc = loc.detach().to("cpu", torch.float32).contiguous()
        lo, hi = torch.aminmax(loc)
        self.lo, self.hi = min(self.lo, float(lo)), max(self.hi, float(hi))
        size = loc.numel() * 4
        if self._bytes + size <= self.budget:
            self._mem[query_id] = loc
            self._bytes += size
            return
        if self._spill is None:
            if self._spill_parent is not None:
                self._spill_parent.mkdir(parents=True, exist_ok=True)
            self._spill = Path(tempfile.mkdtemp(prefix="lcdicd_loc_", dir=self._spill_parent))
        path = self._spill / f"{query_id}.npy"
        np.save(path, loc.numpy())
        self._disk[query_id] = path

    def __getitem__(self, query_id: int) -> torch.Tensor:
        if query_id in self._mem:
            return self._mem[query_id]
        return torch.from_numpy(np.load(self._disk[query_id]))

    def __contains__(self, query_id: int) -> bool:
        return query_id in self._mem or query_id in self._disk

    def __len__(self) -> int:
        return len(self._mem) + len(self._disk)

    def ids(self) -> list[int]:
        return sorted([*self._mem, *self._disk])

    def items(self) -> Iterator[tuple[int, torch.Tensor]]:
        for qid in self.ids():
            yield qid, self[qid]

    @property
    def spilled(self) -> int:
        return len(self._disk)

    def save_npz(self, path: Path) -> Path:
        """All maps as one compressed ``.npz``: key = str(query image id), value = float32 (H, W)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, **{str(q): loc.numpy() for q, loc in self.items()})
        return path

    def close(self) -> None:
        self._mem.clear()
        if self._spill is not None:
            shutil.rmtree(self._spill, ignore_errors=True)
            self._spill = None
        self._disk.clear()
