"""Benchmarks: format v1 (read, validate, write), the synthetic generator, datamodules."""

from lcdicd_zoo.data.format_v1 import (
    Annotation,
    Benchmark,
    Category,
    FormatError,
    ImageRecord,
    Pair,
    TrainPair,
    load_benchmark,
    write_benchmark,
)

__all__ = [
    "Annotation",
    "Benchmark",
    "Category",
    "FormatError",
    "ImageRecord",
    "Pair",
    "TrainPair",
    "load_benchmark",
    "write_benchmark",
]
