"""Change detectors of the zoo, all answering :class:`ChangeDetector`; ``list_methods()`` names them."""

from lcdicd_zoo.methods.base import ChangeDetector, Prediction, PrepareContext, Query
from lcdicd_zoo.methods.registry import METHODS, list_methods
from lcdicd_zoo.methods.sanity import OracleDetector, RandomDetector

__all__ = [
    "METHODS",
    "ChangeDetector",
    "OracleDetector",
    "Prediction",
    "PrepareContext",
    "Query",
    "RandomDetector",
    "list_methods",
]
