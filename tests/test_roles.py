"""Components by role (docs/architecture.md §2, §8): where each lives, how a learned one gets its weights
(the run context), the one helper that builds the context, and cache keys that do not move with a file."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
from helpers import compose
from hydra.utils import instantiate

import lcdicd_zoo
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.features.learned import LearnedFeature
from lcdicd_zoo.proposals.detector import DetectorProposals
from lcdicd_zoo.store.keys import KEYED_AS, class_key, config_key, key_config
from lcdicd_zoo.training import find_or_fit, run_context

PACKAGE = Path(lcdicd_zoo.__file__).parent
OLD_DETECTOR = "lcdicd_zoo.models.proposal_net.proposal.DetectorProposals"


def test_models_holds_no_feature_proposal_retrieval_or_registration_module() -> None:
    """The role files left ``models/``: no ``feature.py``, ``proposal.py``, ``map_index.py``,
    ``retrieval.py``, ``registration.py`` or ``pair_warps.py`` in any family folder."""
    moved = {"feature.py", "proposal.py", "map_index.py", "retrieval.py", "registration.py", "pair_warps.py"}
    left = sorted(str(p.relative_to(PACKAGE)) for p in (PACKAGE / "models").rglob("*.py") if p.name in moved)
    assert left == []


def test_the_leaderboards_learned_retrieval_parts_are_found_from_their_models() -> None:
    """A retrieval part that learns from the benchmark is recognised by its nested model's
    ``learns_from`` (no registry of class paths): place_net and proposal_net under ``model``, the
    bow vocabulary under ``vocabulary``; the training-free thumbnail has none (the refusal of a
    benchmark that lacks the data: tests/test_error_contract.py's leaderboard retrieval case)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from lcdicd_zoo.commands.leaderboard import _learned_models, retrieval_gaps
    from lcdicd_zoo.configs import config_dir

    found = {}
    with initialize_config_dir(config_dir=str(config_dir()), version_base=None):
        for over in ("feature=place_net", "feature=bow", "proposal=detector", "feature=thumbnail"):
            cfg = compose("eval", [over])
            part = over.split("=")[0]
            node = OmegaConf.to_container(cfg[part], resolve=True)
            found[over] = [cls.__name__ for _, cls in _learned_models(node)]
            assert retrieval_gaps({"retrieval": {part: node}}, None) == (None if found[over] else [])
    assert found == {
        "feature=place_net": ["PlaceNetTrainable"],
        "feature=bow": ["BowVocabTrainable"],
        "proposal=detector": ["ProposalNetTrainable"],
        "feature=thumbnail": [],
    }


def test_config_key_is_the_sha256_of_canonical_json() -> None:
    """Worked by hand: {"b": [1, 2], "a": "x"} is written sorted and without spaces,
    ``{"a":"x","b":[1,2]}``; the key is its sha256's first 16 hex digits."""
    expected = hashlib.sha256(b'{"a":"x","b":[1,2]}').hexdigest()[:16]
    assert config_key({"b": [1, 2], "a": "x"}) == expected
    assert json.dumps({"b": [1, 2], "a": "x"}, sort_keys=True, separators=(",", ":")) == '{"a":"x","b":[1,2]}'


def test_a_moved_component_keeps_its_old_class_path_in_keys() -> None:
    """``proposal=detector`` moved from models/proposal_net/proposal.py to proposals/detector.py: its
    fingerprint (the map-feature key) and a config holding it (place_net's key) keep the old path;
    a component that did not move keeps its own."""
    assert KEYED_AS == {"lcdicd_zoo.proposals.detector.DetectorProposals": OLD_DETECTOR}
    assert class_key(object.__new__(DetectorProposals)) == OLD_DETECTOR
    cfg = compose("eval", ["proposal=detector"])
    key = instantiate(cfg.place_net).key(None, RunContext())
    assert key["proposal"]["_target_"] == OLD_DETECTOR
    assert key["module"]["_target_"] == to_plain(cfg.place_net.module)["_target_"]  # not moved: unchanged
    assert key_config({"_target_": "lcdicd_zoo.proposals.grid.Grid5Proposals", "x": [1]}) == {
        "_target_": "lcdicd_zoo.proposals.grid.Grid5Proposals",
        "x": [1],
    }


def test_run_context_reads_each_command_config(tmp_path: Path) -> None:
    """eval: its device, progress and train_missing; export: ``export.train_missing`` (the key named in
    a refusal); train: no eval node, so the defaults (cpu, train what is missing). Each can load weights."""
    ev = compose("eval", ["eval.train_missing=false", "eval.progress=false", "cache_on_mismatch=refuse"])
    ctx = run_context(ev, tmp_path / "a")
    assert (ctx.seed, ctx.device, ctx.work_dir, ctx.train_missing, ctx.progress) == (
        int(ev.seed),
        "cpu",
        tmp_path / "a",
        False,
        False,
    )
    assert (ctx.on_mismatch, ctx.train_missing_key, ctx.fit_or_load) == (
        "refuse",
        "eval.train_missing",
        find_or_fit,
    )
    assert ctx.trainer == to_plain(ev.trainer)
    ex = run_context(
        compose("export", ["export.train_missing=false"]), train_missing_key="export.train_missing"
    )
    assert (ex.train_missing, ex.train_missing_key) == (False, "export.train_missing")
    tr = run_context(compose("train", ["model=generic_ae"]), tmp_path)
    assert (tr.device, tr.train_missing, tr.progress, tr.on_mismatch) == ("cpu", True, True, "rebuild")


def test_a_context_without_the_hook_refuses_to_load_weights() -> None:
    """A bare RunContext (no ``fit_or_load``) names the helper instead of failing somewhere deeper."""
    feature = instantiate(compose("eval", ["feature=generic_ae"]).feature)
    assert isinstance(feature, LearnedFeature)
    with pytest.raises(RuntimeError, match="run_context"):
        feature.prepare(None, RunContext())
