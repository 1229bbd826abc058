"""What the networks of stride-2 stages share (the generic AE, place_net, proposal_net): the preflight
rule on their input size."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from lcdicd_zoo.errors import ConfigError


class StrideTwoStages:
    """A network with one stride-2 stage per ``channels`` entry: ``input_size`` must be divisible by
    ``2**len(channels)``, refused at preflight in one line naming ``<key>.input_size``."""

    @staticmethod
    def check_settings(settings: Mapping[str, Any], key: str) -> None:
        """Preflight: every stage halves the input exactly."""
        factor = 2 ** len(settings["channels"])
        h, w = (int(s) for s in settings["input_size"])
        if h % factor or w % factor:
            raise ConfigError(
                f"{key}.input_size: {[h, w]} must be divisible by 2**len(channels) = {factor} "
                f"({len(settings['channels'])} stride-2 stages)"
            )
