"""Feature extractors: crops -> vectors (contract in :mod:`lcdicd_zoo.features.base`).

Training-free extractors live here; one that needs a trained model lives with that model
(``feature=generic_ae`` is :mod:`lcdicd_zoo.models.generic_ae.feature`).
"""

from lcdicd_zoo.features.base import FeatureExtractor, file_digest

__all__ = ["FeatureExtractor", "file_digest"]
