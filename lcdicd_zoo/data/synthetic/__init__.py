"""The embedded procedural cross-season benchmark generator (a stand-in for NCLT cross-season LCD-ICD).

``generate_benchmark(SyntheticConfig(), out_dir)`` writes a format-v1 folder; ``render_view`` renders
one view with its object masks (for checks). See ``generator.py`` for the annotation rule.
"""

from lcdicd_zoo.data.synthetic.config import (
    CATEGORIES,
    GENERATOR_VERSION,
    PRESET_OVERRIDES,
    SESSIONS,
    CameraConfig,
    CategoryWeights,
    ObjectsConfig,
    SeasonsConfig,
    SeasonStyle,
    SyntheticConfig,
    preset_config,
    preset_name,
)
from lcdicd_zoo.data.synthetic.generator import ANNOTATION_RULE, PAIRINGS, generate_benchmark, plan_places
from lcdicd_zoo.data.synthetic.render import RenderedView, render_view

__all__ = [
    "ANNOTATION_RULE",
    "CATEGORIES",
    "GENERATOR_VERSION",
    "PAIRINGS",
    "PRESET_OVERRIDES",
    "SESSIONS",
    "CameraConfig",
    "CategoryWeights",
    "ObjectsConfig",
    "RenderedView",
    "SeasonStyle",
    "SeasonsConfig",
    "SyntheticConfig",
    "generate_benchmark",
    "plan_places",
    "preset_config",
    "preset_name",
    "render_view",
]
