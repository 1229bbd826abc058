"""Configuration of the procedural cross-season benchmark: dataclasses, presets and the config hash.

Every knob of the generator lives here. ``SyntheticConfig()`` is the ``default`` preset and equals the
``generator`` section of ``conf/data/synthetic.yaml``; ``PRESET_OVERRIDES`` holds what the ``tiny`` and
``paper`` presets change (the same keys as ``conf/data/synthetic_tiny.yaml`` / ``synthetic_paper.yaml``).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from lcdicd_zoo.markers import MAX_SIDE  # pixels: an image's side (every image and input size's bound too)

#: generous bounds (README, "Command line", **Errors.**): a typo is refused instead of hanging or
#: running out of memory
MAX_PLACES = 100_000  # places of one kind (route, distractor, train)
# Bump whenever the generator's output (any image byte or JSON value) changes for the same config.
# 1.1.0: train images carry their objects' boxes (format 1.2); 1.2.0: train pairs (format 1.3)
GENERATOR_VERSION = "1.2.0"

SESSIONS = ("WI", "SP", "SU", "AU")
CATEGORIES = ("car", "pedestrian", "construction_machine", "poster", "table", "whiteboard")

RGB = tuple[float, float, float]


def _f(default: Any, doc: str) -> Any:
    """A dataclass field with a one-line doc (used as the YAML comment)."""
    if isinstance(default, (list, dict)) or dataclasses.is_dataclass(default):
        return field(default_factory=lambda: copy.deepcopy(default), metadata={"doc": doc})
    return field(default=default, metadata={"doc": doc})


@dataclass
class CameraConfig:
    """Per-view camera jitter: each (place, session) view warps the canonical frame differently."""

    max_shift_frac: float = _f(0.06, "max translation, fraction of the output width/height")
    max_scale_change: float = _f(0.08, "max zoom change, relative (0.08 = x0.93..x1.08)")
    max_rotation_deg: float = _f(3.0, "max in-plane rotation in degrees")
    max_perspective_frac: float = _f(0.03, "max displacement of each corner, fraction of the output width")


@dataclass
class CategoryWeights:
    """Relative frequencies of the categories within the slots that can hold them."""

    car: float = _f(1.0, "road slots")
    construction_machine: float = _f(0.35, "road slots")
    pedestrian: float = _f(1.0, "sidewalk slots")
    table: float = _f(0.5, "sidewalk slots")
    whiteboard: float = _f(0.5, "sidewalk slots")
    poster: float = _f(1.0, "facade slots (the only facade category)")


@dataclass
class ObjectsConfig:
    """Changing objects: slots per place, how they are filled per session, and the annotation rule."""

    road_slots_min: int = _f(1, "min road slots per place (car, construction_machine)")
    road_slots_max: int = _f(2, "max road slots per place")
    sidewalk_slots_min: int = _f(1, "min sidewalk slots per place (pedestrian, table, whiteboard)")
    sidewalk_slots_max: int = _f(2, "max sidewalk slots per place")
    facade_slots_min: int = _f(0, "min facade slots per place (poster)")
    facade_slots_max: int = _f(1, "max facade slots per place")
    fill_prob: float = _f(
        0.4, "probability that a slot holds an object in a session (independent per session)"
    )
    same_object_prob: float = _f(
        0.6, "probability that a filled slot holds the slot's resident object (else a one-session object)"
    )
    size_scale: float = _f(1.0, "multiplies every object's size")
    static_clutter_max: int = _f(3, "max never-changing props per place (benches, bins, bollards, signs)")
    min_visible_area_frac: float = _f(
        0.002, "annotate a change only if its pixels in the query cover at least this fraction of the image"
    )
    min_visible_side_px: int = _f(4, "and only if its clipped box is at least this many pixels wide and high")
    category_weights: CategoryWeights = _f(CategoryWeights(), "relative category frequencies per slot kind")


@dataclass
class SeasonStyle:
    """The appearance of one session (season). Colours are RGB in [0, 1]."""

    foliage_density: float = _f(1.0, "leaf cover of deciduous crowns, 0 = bare branches")
    foliage_rgb: RGB = _f((0.2, 0.4, 0.13), "main leaf colour")
    foliage_alt_rgb: RGB = _f((0.3, 0.45, 0.15), "second leaf colour, mixed in by a noise field")
    branch_snow: float = _f(0.0, "snow on branches, crowns and object tops, 0..1")
    ground_snow: float = _f(0.0, "fraction of lawns covered by snow")
    pavement_snow: float = _f(0.0, "fraction of sidewalk / road covered by snow or slush")
    fallen_leaves: float = _f(0.0, "density of fallen leaves on the ground, 0..1")
    grass_rgb: RGB = _f((0.3, 0.5, 0.18), "grass colour (where not snow-covered)")
    sky_top_rgb: RGB = _f((0.25, 0.45, 0.85), "sky colour at the top of the image")
    sky_horizon_rgb: RGB = _f((0.62, 0.75, 0.92), "sky colour at the horizon")
    cloud_cover: float = _f(0.3, "fraction of sky covered by clouds")
    brightness: float = _f(1.0, "global exposure gain")
    contrast: float = _f(1.0, "global contrast around mid-grey")
    color_temperature: float = _f(0.0, "-1 = cold / blue .. +1 = warm / orange")
    saturation: float = _f(1.0, "colour saturation gain")
    shadow_strength: float = _f(0.5, "darkening inside cast shadows, 0 = overcast")
    shadow_length: float = _f(0.5, "cast shadow length relative to the object height (low sun = long)")
    haze: float = _f(0.0, "blend towards a haze colour growing with distance, 0..1")
    snowfall: float = _f(0.0, "density of falling snowflakes, 0..1")
    noise_sigma: float = _f(2.5, "sensor noise standard deviation in 8-bit levels")
    blur_sigma: float = _f(0.4, "Gaussian blur sigma in pixels at 320 px width, scaled with the width")
    illumination_jitter: float = _f(0.06, "per-view random variation of exposure and white balance")


@dataclass
class SeasonsConfig:
    """One :class:`SeasonStyle` per session; the session names are the field names."""

    WI: SeasonStyle = _f(
        SeasonStyle(
            foliage_density=0.0,
            foliage_rgb=(0.42, 0.38, 0.3),
            foliage_alt_rgb=(0.5, 0.47, 0.4),
            branch_snow=0.8,
            ground_snow=0.92,
            pavement_snow=0.35,
            fallen_leaves=0.0,
            grass_rgb=(0.45, 0.42, 0.32),
            sky_top_rgb=(0.7, 0.74, 0.79),
            sky_horizon_rgb=(0.86, 0.88, 0.9),
            cloud_cover=0.95,
            brightness=1.04,
            contrast=0.78,
            color_temperature=-0.45,
            saturation=0.65,
            shadow_strength=0.1,
            shadow_length=0.9,
            haze=0.35,
            snowfall=0.5,
            noise_sigma=4.0,
            blur_sigma=0.7,
            illumination_jitter=0.06,
        ),
        "winter: bare / snow-laden trees, snow cover, overcast, snowfall",
    )
    SP: SeasonStyle = _f(
        SeasonStyle(
            foliage_density=0.5,
            foliage_rgb=(0.55, 0.74, 0.3),
            foliage_alt_rgb=(0.72, 0.8, 0.4),
            branch_snow=0.0,
            ground_snow=0.0,
            pavement_snow=0.0,
            fallen_leaves=0.0,
            grass_rgb=(0.42, 0.6, 0.24),
            sky_top_rgb=(0.45, 0.62, 0.86),
            sky_horizon_rgb=(0.76, 0.83, 0.92),
            cloud_cover=0.5,
            brightness=1.0,
            contrast=0.95,
            color_temperature=0.0,
            saturation=1.0,
            shadow_strength=0.35,
            shadow_length=0.6,
            haze=0.12,
            snowfall=0.0,
            noise_sigma=3.0,
            blur_sigma=0.45,
            illumination_jitter=0.07,
        ),
        "spring: light-green sparse leaves, wet fresh grass, mixed sky",
    )
    SU: SeasonStyle = _f(
        SeasonStyle(
            foliage_density=1.0,
            foliage_rgb=(0.16, 0.34, 0.11),
            foliage_alt_rgb=(0.26, 0.44, 0.14),
            branch_snow=0.0,
            ground_snow=0.0,
            pavement_snow=0.0,
            fallen_leaves=0.0,
            grass_rgb=(0.3, 0.5, 0.17),
            sky_top_rgb=(0.22, 0.42, 0.84),
            sky_horizon_rgb=(0.62, 0.75, 0.93),
            cloud_cover=0.2,
            brightness=1.08,
            contrast=1.18,
            color_temperature=0.15,
            saturation=1.15,
            shadow_strength=0.6,
            shadow_length=0.35,
            haze=0.05,
            snowfall=0.0,
            noise_sigma=2.5,
            blur_sigma=0.35,
            illumination_jitter=0.06,
        ),
        "summer: dense dark-green crowns, bright sun, strong short shadows",
    )
    AU: SeasonStyle = _f(
        SeasonStyle(
            foliage_density=0.75,
            foliage_rgb=(0.82, 0.38, 0.1),
            foliage_alt_rgb=(0.85, 0.68, 0.16),
            branch_snow=0.0,
            ground_snow=0.0,
            pavement_snow=0.0,
            fallen_leaves=0.55,
            grass_rgb=(0.5, 0.5, 0.25),
            sky_top_rgb=(0.52, 0.6, 0.74),
            sky_horizon_rgb=(0.82, 0.8, 0.78),
            cloud_cover=0.6,
            brightness=0.9,
            contrast=1.0,
            color_temperature=0.45,
            saturation=0.95,
            shadow_strength=0.4,
            shadow_length=0.8,
            haze=0.15,
            snowfall=0.0,
            noise_sigma=3.5,
            blur_sigma=0.5,
            illumination_jitter=0.07,
        ),
        "autumn: orange-red crowns, fallen leaves, warm low sun",
    )


@dataclass
class SyntheticConfig:
    """All knobs of the generator. The defaults are the ``default`` preset."""

    seed: int = _f(0, "master seed; every view's RNG derives from (seed, place, session, purpose)")
    image_width: int = _f(320, "output image width in pixels")
    image_height: int = _f(240, "output image height in pixels")
    canvas_scale: float = _f(1.3, "canonical scene frame size / output size (room for camera jitter)")
    n_route_places: int = _f(80, "places with queries and GT references")
    queries_per_place: int = _f(3, "queries per route place, each a (query, reference) season pairing")
    n_distractor_places: int = _f(100, "map-only places without annotations (the paper's distractors)")
    distractor_sessions_per_place: int = _f(2, "sessions rendered per distractor place (1..4)")
    n_train_places: int = _f(40, "independent places for training the generic AE")
    train_sessions_per_place: int = _f(4, "sessions rendered per train place (1..4)")
    train_pairs_per_place: int = _f(
        12, "train pairs per train place: ordered (query, reference) session pairings (0..12, <= n*(n-1))"
    )
    n_building_styles: int = _f(6, "shared facade styles (small => places look alike)")
    n_tree_styles: int = _f(4, "shared tree styles")
    season_strength: float = _f(
        1.0, "scales every season's deviation from the mean season (0 = no season change)"
    )
    camera: CameraConfig = _f(CameraConfig(), "viewpoint jitter")
    objects: ObjectsConfig = _f(ObjectsConfig(), "changing objects and the annotation rule")
    seasons: SeasonsConfig = _f(SeasonsConfig(), "appearance of each session")

    # ------------------------------------------------------------------ (de)serialisation

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (tuples as lists), the form of the YAML ``generator`` section."""
        return _to_plain(dataclasses.asdict(self))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SyntheticConfig:
        """From a (partial) nested mapping: missing keys keep defaults, unknown keys raise ValueError."""
        if not isinstance(d, Mapping):
            raise ValueError(f"generator: expected a mapping, got {type(d).__name__} {d!r}")
        # Merge over the defaults first so that a partial nested section (e.g. one season key) keeps the
        # other defaults of that section rather than the field type's defaults.
        cfg = _build(cls, deep_merge(cls().to_dict(), d), "generator")
        cfg.validate()
        return cfg

    def config_hash(self) -> str:
        """First 16 hex chars of sha256 over canonical JSON of the config plus GENERATOR_VERSION."""
        payload = json.dumps(
            {"generator_version": GENERATOR_VERSION, "config": self.to_dict()},
            sort_keys=True,
            separators=(",", ":"),
        )
        return hashlib.sha256(payload.encode("utf-8")).hexdigest()[:16]

    def season(self, name: str) -> SeasonStyle:
        return getattr(self.seasons, name)

    def validate(self) -> None:
        """Raise ValueError naming the key of the first out-of-range value."""
        o = self.objects
        checks: list[tuple[str, bool, str]] = [
            ("seed", self.seed >= 0, "must be >= 0"),
            ("image_width", self.image_width >= 16, "must be >= 16"),
            ("image_height", self.image_height >= 16, "must be >= 16"),
            ("image_width", self.image_width <= MAX_SIDE, f"must be <= {MAX_SIDE}"),
            ("image_height", self.image_height <= MAX_SIDE, f"must be <= {MAX_SIDE}"),
            ("canvas_scale", 1.0 <= self.canvas_scale <= 3.0, "must be in [1, 3]"),
            ("n_route_places", self.n_route_places >= 0, "must be >= 0"),
            ("n_route_places", self.n_route_places <= MAX_PLACES, f"must be <= {MAX_PLACES}"),
            ("queries_per_place", 1 <= self.queries_per_place <= 12, "must be in [1, 12]"),
            ("n_distractor_places", self.n_distractor_places >= 0, "must be >= 0"),
            ("n_distractor_places", self.n_distractor_places <= MAX_PLACES, f"must be <= {MAX_PLACES}"),
            ("distractor_sessions_per_place", 1 <= self.distractor_sessions_per_place <= 4, "must be 1..4"),
            ("n_train_places", self.n_train_places >= 0, "must be >= 0"),
            ("n_train_places", self.n_train_places <= MAX_PLACES, f"must be <= {MAX_PLACES}"),
            ("train_sessions_per_place", 1 <= self.train_sessions_per_place <= 4, "must be 1..4"),
            ("train_pairs_per_place", 0 <= self.train_pairs_per_place <= 12, "must be 0..12"),
            ("n_building_styles", self.n_building_styles >= 1, "must be >= 1"),
            ("n_building_styles", self.n_building_styles <= 1000, "must be <= 1000"),
            ("n_tree_styles", self.n_tree_styles >= 1, "must be >= 1"),
            ("n_tree_styles", self.n_tree_styles <= 1000, "must be <= 1000"),
            ("season_strength", 0.0 <= self.season_strength <= 2.0, "must be in [0, 2]"),
            (
                "objects.road_slots_max",
                0 <= o.road_slots_min <= o.road_slots_max <= 6,
                "need 0 <= min <= max <= 6",
            ),
            (
                "objects.sidewalk_slots_max",
                0 <= o.sidewalk_slots_min <= o.sidewalk_slots_max <= 6,
                "need 0 <= min <= max <= 6",
            ),
            (
                "objects.facade_slots_max",
                0 <= o.facade_slots_min <= o.facade_slots_max <= 4,
                "need 0 <= min <= max <= 4",
            ),
            ("objects.fill_prob", 0.0 <= o.fill_prob <= 1.0, "must be in [0, 1]"),
            ("objects.same_object_prob", 0.0 <= o.same_object_prob <= 1.0, "must be in [0, 1]"),
            ("objects.size_scale", 0.2 <= o.size_scale <= 3.0, "must be in [0.2, 3]"),
            ("objects.static_clutter_max", 0 <= o.static_clutter_max <= 8, "must be in [0, 8]"),
            ("objects.min_visible_area_frac", 0.0 <= o.min_visible_area_frac < 1.0, "must be in [0, 1)"),
            ("objects.min_visible_side_px", o.min_visible_side_px >= 1, "must be >= 1"),
            ("camera.max_shift_frac", 0.0 <= self.camera.max_shift_frac <= 0.3, "must be in [0, 0.3]"),
            ("camera.max_scale_change", 0.0 <= self.camera.max_scale_change <= 0.5, "must be in [0, 0.5]"),
            ("camera.max_rotation_deg", 0.0 <= self.camera.max_rotation_deg <= 30.0, "must be in [0, 30]"),
            (
                "camera.max_perspective_frac",
                0.0 <= self.camera.max_perspective_frac <= 0.2,
                "must be in [0, 0.2]",
            ),
        ]
        for name, ok, msg in checks:
            if not ok:
                raise ValueError(f"generator.{name}: {msg}, got {_get(self, name)!r}")
        weights = dataclasses.asdict(o.category_weights)
        for name, w in weights.items():
            if w < 0:
                raise ValueError(f"generator.objects.category_weights.{name}: must be >= 0, got {w}")
        for kinds in (("car", "construction_machine"), ("pedestrian", "table", "whiteboard"), ("poster",)):
            if sum(weights[k] for k in kinds) <= 0:
                raise ValueError(f"generator.objects.category_weights: {kinds} must not all be 0")
        for s in SESSIONS:
            st = self.season(s)
            for key in ("foliage_density", "branch_snow", "ground_snow", "pavement_snow", "fallen_leaves",
                        "cloud_cover", "shadow_strength", "haze", "snowfall"):  # fmt: skip
                v = getattr(st, key)
                if not 0.0 <= v <= 1.0:
                    raise ValueError(f"generator.seasons.{s}.{key}: must be in [0, 1], got {v}")
            for key in ("noise_sigma", "blur_sigma", "illumination_jitter", "shadow_length"):
                if getattr(st, key) < 0:
                    raise ValueError(f"generator.seasons.{s}.{key}: must be >= 0")
            for key in ("brightness", "contrast", "saturation"):
                if not 0.0 < getattr(st, key) <= 3.0:
                    raise ValueError(f"generator.seasons.{s}.{key}: must be in (0, 3]")
            for key in ("foliage_rgb", "foliage_alt_rgb", "grass_rgb", "sky_top_rgb", "sky_horizon_rgb"):
                if not all(0.0 <= v <= 1.0 for v in getattr(st, key)):
                    raise ValueError(f"generator.seasons.{s}.{key}: colour components must be in [0, 1]")


# ---------------------------------------------------------------------------------------------- helpers


def _get(obj: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def _to_plain(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _to_plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_to_plain(x) for x in v]
    return v


def _build(cls: type, d: Any, where: str) -> Any:
    if not isinstance(d, Mapping):
        raise ValueError(f"{where}: expected a mapping, got {type(d).__name__} {d!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in d:
        if key not in fields:
            raise ValueError(f"{where}: unknown key '{key}' (known keys: {', '.join(fields)})")
    kwargs: dict[str, Any] = {}
    for name in fields:
        path = f"{where}.{name}"
        tp = hints[name]
        if name not in d:
            continue
        value = d[name]
        if dataclasses.is_dataclass(tp):
            kwargs[name] = _build(tp, value, path)
        else:
            kwargs[name] = _coerce(tp, value, path)
    # Missing nested sections keep their defaults via the dataclass default factories.
    return cls(**kwargs)


def _coerce(tp: Any, value: Any, where: str) -> Any:
    if tp is bool:
        if not isinstance(value, bool):
            raise ValueError(f"{where}: expected true/false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{where}: expected an integer, got {value!r}")
        return int(value)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ValueError(f"{where}: expected a string, got {value!r}")
        return value
    if typing.get_origin(tp) is tuple:
        args = typing.get_args(tp)
        # Any sequence (list, tuple, OmegaConf ListConfig) of the right length.
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != len(args):
            raise ValueError(f"{where}: expected a list of {len(args)} numbers, got {value!r}")
        return tuple(_coerce(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=True)))
    raise TypeError(f"{where}: unsupported field type {tp!r}")  # pragma: no cover - a bug in this module


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` merged in recursively (dicts merge, everything else replaces)."""
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


# ---------------------------------------------------------------------------------------------- presets

# What each preset changes relative to the default; these are exactly the ``generator`` keys of the
# preset YAML files (tests compare them).
PRESET_OVERRIDES: dict[str, dict[str, Any]] = {
    "default": {},
    "tiny": {
        "image_width": 96,
        "image_height": 72,
        "n_route_places": 6,
        "queries_per_place": 2,
        "n_distractor_places": 8,
        "distractor_sessions_per_place": 4,
        "n_train_places": 3,
    },
    "paper": {
        "image_width": 616,
        "image_height": 808,
        "n_route_places": 330,
        "n_distractor_places": 1000,
        "n_train_places": 250,
    },
}


def preset_config(name: str) -> SyntheticConfig:
    """The named preset (``default``, ``tiny`` or ``paper``)."""
    if name not in PRESET_OVERRIDES:
        raise ValueError(f"unknown synthetic preset {name!r}; expected one of {sorted(PRESET_OVERRIDES)}")
    return SyntheticConfig.from_dict(deep_merge(SyntheticConfig().to_dict(), PRESET_OVERRIDES[name]))


def preset_name(cfg: SyntheticConfig) -> str:
    """The preset ``cfg`` equals, or ``'custom'``. The seed is ignored (a reseeded preset is that preset)."""
    d = cfg.to_dict()
    d["seed"] = 0
    for name in PRESET_OVERRIDES:
        p = preset_config(name).to_dict()
        p["seed"] = 0
        if p == d:
            return name
    return "custom"


def field_docs(cls: type) -> dict[str, str]:
    """``{field name: doc}`` of a config dataclass (the YAML comments)."""
    return {f.name: f.metadata.get("doc", "") for f in dataclasses.fields(cls)}
