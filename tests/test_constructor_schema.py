"""The constructor is the schema (docs/architecture.md §3): preflight reads a component's settings from
its ``_target_``'s constructor. Every ``_target_`` under conf/ resolves to a class; every option of every
config group composes and passes preflight, and a wrong type fed to one of its annotated settings is
refused in one line naming the full key; ranges, choices and the components' own cross-setting rules
are refused as worked out by hand below. Preflight only: no component is built (optimisers aside, which
are built on a one-parameter dummy as before)."""

from __future__ import annotations

import copy
import re
import typing
from typing import Annotated, Any, Literal

import pytest
from helpers import compose
from omegaconf import OmegaConf

from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import Check, Min, PositiveInt
from lcdicd_zoo.schema import validate
from lcdicd_zoo.schema.commands import plain
from lcdicd_zoo.schema.components import check_component, settings_of
from lcdicd_zoo.schema.construct import _locate

CONF = config_dir()
TARGET = re.compile(r"_target_:\s*([A-Za-z_][\w.]*)")
#: groups whose options are placed at the top level with ``+group=option`` (not in a command's defaults)
ADDED = ("experiment", "ae_variant", "ablation_arm", "reference_parts")
#: groups of whole-run settings (no ``_target_`` of their own): composed and preflighted, no wrong type fed
SETTINGS_ONLY = ("experiment", "ae_variant", "ablation_arm")


def _targets() -> list[tuple[str, str]]:
    found = set()
    for path in sorted(CONF.rglob("*.yaml")):
        for target in TARGET.findall(path.read_text(encoding="utf-8")):
            found.add((str(path.relative_to(CONF)), target))
    return sorted(found)


@pytest.mark.parametrize(("where", "target"), _targets())
def test_every_target_under_conf_resolves_to_a_class(where: str, target: str) -> None:
    """A renamed or moved class fails here (its configs would otherwise not build)."""
    assert isinstance(_locate(target), type), f"{where}: {target} is not a class"


def test_the_target_table_is_not_empty() -> None:
    """The regex finds the targets (more than the 60 shipped component classes, the optimisers...)."""
    assert len({t for _, t in _targets()}) >= 60


def _options() -> list[tuple[str, str]]:
    groups = sorted(p.name for p in CONF.iterdir() if p.is_dir())
    return [(g, p.stem) for g in groups for p in sorted((CONF / g).glob("*.yaml"))]


def _composed(
    group: str, option: str, extra: list[str]
) -> tuple[str, dict[str, Any], str | None, str | None]:
    """(command, its config as plain containers, the model choice, the key of the option's node)."""
    if group == "model":
        command, overrides, model, key = "train", [f"model={option}"], option, option
    elif group == "method":
        command, overrides, model, key = "eval", [f"methods=[{option}]"], None, f"method.{option}"
    elif group == "converter":
        overrides = [f"converter={option}", f"convert.src={CONF}", "convert.dst=/tmp/lcdicd_zoo_test_out"]
        command, model, key = "convert", None, "converter"
    elif group in ADDED:
        command, overrides, model = "eval", [f"+{group}={option}"], None
        key = None if group in SETTINGS_ONLY else group
    else:
        command, overrides, model, key = "eval", [f"{group}={option}"], None, group
    cfg = compose(command, [*overrides, *extra], return_hydra_config=True)
    return command, plain(cfg), model, key


def _node(config: dict[str, Any], key: str) -> dict[str, Any]:
    node = config
    for part in key.split("."):
        node = node[part]
    return node


def _wrong(tp: Any) -> Any | None:
    """A value of the wrong type for a plain setting's type (None: not a plain setting)."""
    while typing.get_origin(tp) is Annotated:
        if any(isinstance(m, Check) for m in typing.get_args(tp)[1:]):
            return None
        tp = typing.get_args(tp)[0]
    if typing.get_origin(tp) is Literal:
        return ["not", "a", "choice"]
    if tp is bool:
        return "yes"
    if tp in (int, float):
        return "abc"
    if tp is str:
        return 12345
    return None


def _wrong_setting(node: dict[str, Any]) -> tuple[str, Any] | None:
    """The first setting of the node's constructor with a plain type, and a wrong value for it."""
    settings = settings_of(_locate(node["_target_"]))
    for name, (tp, _default) in settings.params.items():
        wrong = _wrong(tp)
        if name in node and wrong is not None:
            return name, wrong
    return None


@pytest.mark.parametrize(("group", "option"), _options())
def test_every_option_of_every_group_passes_and_a_wrong_type_names_its_key(
    group: str, option: str, request: pytest.FixtureRequest
) -> None:
    extra = [f"data.root={request.getfixturevalue('small_benchmark')}"] if option == "folder" else []
    command, config, model, key = _composed(group, option, extra)
    validate(command, config, model=model)
    if key is None:
        return
    bad = copy.deepcopy(config)
    node = _node(bad, key)
    if group in ("data", "trainer"):  # settings of the run, not a component: one of their own keys
        name = {"data": "check_images" if option == "folder" else "workers", "trainer": "log_every_n_steps"}
        name, wrong = name[group], "abc"
    else:
        picked = _wrong_setting(node)
        name, wrong = picked if picked is not None else ("no_such_setting", 1)  # it takes no plain setting
    node[name] = wrong
    with pytest.raises(ConfigError) as refused:
        validate(command, bad, model=model)
    assert str(refused.value).startswith(f"{key}.{name}: "), str(refused.value)


def _refusal(node: dict[str, Any], key: str = "x") -> str:
    with pytest.raises(ConfigError) as refused:
        check_component(node, key)
    return str(refused.value)


def test_ranges_and_choices_are_read_from_the_constructor() -> None:
    """Hand-worked: RegionProposals.max_area is a number in (0, 1]: 0 is out; FaissIndex.kind one of four;
    HomographyRegistration.ratio in (0, 1]; PatchKNNDetector.source map | reference."""
    regions = "lcdicd_zoo.proposals.regions.RegionProposals"
    assert _refusal({"_target_": regions, "max_area": 0}, "proposal") == (
        "proposal.max_area: expected a number in (0, 1], got 0"
    )
    check_component({"_target_": regions, "max_area": 1}, "proposal")  # the closed end
    assert _refusal({"_target_": "lcdicd_zoo.retrieval.index.FaissIndex", "depth": 0}, "index") == (
        "index.depth: expected a positive int, got 0"
    )
    registration = "lcdicd_zoo.registration.homography.HomographyRegistration"
    assert _refusal({"_target_": registration, "ratio": 1.5}, "registration") == (
        "registration.ratio: expected a number in (0, 1], got 1.5"
    )
    assert _refusal({"_target_": registration, "features": "surf"}, "registration") == (
        "registration.features: expected one of 'orb', 'akaze', 'sift', 'none', got 'surf'"
    )


def test_cross_setting_rules_are_the_components_own() -> None:
    """Hand-worked: HOG at 16 x 16 px with 8 px cells holds 2 x 2 cells, fewer than a 3 x 3 block;
    dense proposals with 2 sizes and 3 strides; a bag of 300 words from 200 descriptors; an autoencoder
    of 4 stride-2 stages (factor 16) on 100 x 100 px (100 % 16 = 4); FC-Siam's two stages with one depth."""
    hog = {"_target_": "lcdicd_zoo.features.hog.HOGFeature", "size": [16, 16], "cell": 8, "block": 3}
    assert _refusal(hog, "feature") == (
        "feature.size: [16, 16] holds [2, 2] cells of 8 px, fewer than one block of 3 x 3 cells"
    )
    hog["block"] = 2  # 2 x 2 cells hold one 2 x 2 block
    check_component(hog, "feature")
    dense = {"_target_": "lcdicd_zoo.proposals.dense.DenseProposals", "sizes": [0.25, 0.5]}
    dense["strides"] = [0.1, 0.2, 0.3]
    assert (
        _refusal(dense, "proposal") == "proposal.strides: need one stride per size, got 3 strides for 2 sizes"
    )
    bow = compose("eval", ["feature=bow"]).bow_vocab
    bow = {**OmegaConf.to_container(bow, resolve=True), "words": 300, "max_descriptors": 200}
    assert _refusal(bow, "bow_vocab") == "bow_vocab.max_descriptors: 200 is fewer than words=300"
    siam = {"_target_": "lcdicd_zoo.models.siamese.torch_model.FCSiam", "channels": [8, 16], "depths": [2]}
    assert _refusal(siam, "net") == "net.depths: one per stage of channels, got 1 depths for 2 stages"
    net = {"_target_": "lcdicd_zoo.models.generic_ae.torch_model.ConvAutoencoder", "input_size": [100, 100]}
    assert _refusal(net, "net") == (  # the defaults fill in channels: (128, 64, 32, 16), four stages
        "net.input_size: [100, 100] must be divisible by 2**len(channels) = 16 (4 stride-2 stages)"
    )


def test_a_nested_node_is_checked_by_its_own_target_and_a_missing_key_is_named() -> None:
    """LCDICDDetector annotates ``feature`` as a FeatureExtractor; the node given there is a HOG, and
    HOG's own ``cell`` is what is refused. A trainable without its required ``max_epochs`` names it."""
    method = plain(compose("eval", []))["method"]["lcdicd"]
    method["feature"] = {"_target_": "lcdicd_zoo.features.hog.HOGFeature", "cell": 0}
    assert _refusal(method, "method.lcdicd") == "method.lcdicd.feature.cell: expected a positive int, got 0"
    method["feature"] = 3  # not a node: the annotation asks for a component
    assert _refusal(method, "method.lcdicd") == (
        "method.lcdicd.feature: expected a config node with a _target_, got 3"
    )
    model = plain(compose("train", []))["generic_ae"]
    del model["max_epochs"]
    assert (
        _refusal(model, "generic_ae") == "generic_ae.max_epochs: expected a positive int, the key is missing"
    )


class OwnFeature:
    """A user's own component: annotated as far as its author cared to."""

    def __init__(self, bins: PositiveInt = 8, space: Literal["rgb", "hsv"] = "rgb", anything=None) -> None:
        self.bins, self.space, self.anything = bins, space, anything


class OpenFeature:
    def __init__(self, bins: Annotated[int, Min(2)] = 8, **extra: Any) -> None:
        self.bins, self.extra = bins, extra


def test_a_users_own_target_is_checked_by_its_signature() -> None:
    own = f"{__name__}.OwnFeature"
    check_component({"_target_": own, "bins": 4, "anything": {"a": [1]}}, "feature")  # unannotated: anything
    assert _refusal({"_target_": own, "bins": 0}, "feature") == "feature.bins: expected a positive int, got 0"
    assert _refusal({"_target_": own, "space": "lab"}, "feature") == (
        "feature.space: expected one of 'rgb', 'hsv', got 'lab'"
    )
    assert _refusal({"_target_": own, "colour": 1}, "feature") == (
        "feature.colour: unknown key; OwnFeature takes bins, space, anything"
    )
    check_component({"_target_": f"{__name__}.OpenFeature", "colour": 1}, "feature")  # **extra takes it
    assert _refusal({"_target_": f"{__name__}.OpenFeature", "bins": 1}, "feature") == (
        "feature.bins: expected an int in [2, inf], got 1"
    )
    check_component({"_target_": "mypkg.not_installed.Feature", "whatever": 1}, "feature")  # left to the run
    assert _refusal({"_target_": "lcdicd_zoo.features.nope.Gone"}, "feature").startswith(
        "feature._target_: cannot import 'lcdicd_zoo.features.nope.Gone'"
    )


def test_the_unknown_method_message_is_the_same_at_preflight_and_at_run_time() -> None:
    from lcdicd_zoo.commands.eval import build_method

    cfg = compose("eval", ["methods=[random,nosuch]"])
    with pytest.raises(ConfigError) as at_preflight:
        validate("eval", cfg)
    with pytest.raises(ConfigError) as at_run:
        build_method(cfg, "nosuch")
    assert str(at_preflight.value) == str(at_run.value)
    assert str(at_run.value).startswith("methods: unknown method 'nosuch'; configured: ['ae_baseline', ")
