"""Feature extractors: crops -> vectors (contract in :mod:`lcdicd_zoo.features.base`)."""

from lcdicd_zoo.features.base import FEATURES, FeatureExtractor, list_features

__all__ = ["FEATURES", "FeatureExtractor", "list_features"]
