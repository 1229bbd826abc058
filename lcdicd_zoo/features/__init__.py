"""Feature extractors: crops -> vectors (contract in :mod:`lcdicd_zoo.features.base`).

Every extractor lives here, learned or not; a learned one (``generic_ae``, ``place_net``, ``bow``)
gets its weights through the run context (:mod:`lcdicd_zoo.features.learned`).
"""

from lcdicd_zoo.features.base import FeatureExtractor

__all__ = ["FeatureExtractor"]
