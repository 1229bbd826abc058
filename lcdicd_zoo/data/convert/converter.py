"""The converter interface: a dataset's native layout in, images, pairs and changes into a builder."""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path

from lcdicd_zoo.data.convert.builder import BenchmarkBuilder


class Converter(ABC):
    """Reads one dataset's native layout and adds its images, pairs and changes to a builder.

    A converter's name is its ``conf/converter/`` file's name; its constructor arguments are that
    file's keys (``convert.*`` holds what every converter shares: image copying, minimum area, ...).
    """

    @abstractmethod
    def convert(self, src: Path, out: BenchmarkBuilder) -> None:
        """Add everything under ``src`` to ``out``; raise :class:`ConvertError` on a bad layout."""
