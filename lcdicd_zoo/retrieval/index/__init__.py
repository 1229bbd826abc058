"""Map index backends for the LCD-ICD search (docs/architecture.md §6.13): one interface,
:class:`MapIndex`; ``dense`` (today's one cdist matrix), ``exact`` (chunked GEMM, identical results),
``faiss`` (flat, IVF-Flat, IVF-PQ, HNSW: approximate)."""

from lcdicd_zoo.retrieval.index.base import Found, MapIndex, NBNNWeights
from lcdicd_zoo.retrieval.index.dense import DenseIndex
from lcdicd_zoo.retrieval.index.exact import ExactIndex, gemm_tolerance
from lcdicd_zoo.retrieval.index.faiss_index import FaissIndex

__all__ = ["DenseIndex", "ExactIndex", "FaissIndex", "Found", "MapIndex", "NBNNWeights", "gemm_tolerance"]
