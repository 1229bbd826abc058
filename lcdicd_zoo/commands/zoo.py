"""``python -m lcdicd_zoo zoo``: rerun the zoo cards and rewrite their numbers (index: ``leaderboard``)."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from lcdicd_zoo.schema import validate
from lcdicd_zoo.zoo import load_cards, run_card, update_card
from lcdicd_zoo.zoo.cards import eval_command


def run(cfg: DictConfig) -> list[str]:
    validate("zoo", cfg)
    root = Path(cfg.zoo.root).expanduser()
    names = list(cfg.zoo.cards) if cfg.zoo.cards is not None else None
    overrides = [str(o) for o in cfg.zoo.overrides]
    cards = load_cards(root, names)
    for card in cards:
        metrics = run_card(card, overrides, Path(cfg.output_dir) / card.name)
        command = " ".join(eval_command(card, overrides))
        update_card(card, [metrics], command, float(metrics["eval_s"]), key=card.method)
        print(f"{card.name}: {card.folder / 'metafile.yml'} updated")
    print(
        f"index: `python -m lcdicd_zoo leaderboard` rewrites {root / 'README.md'} from one run of all cards"
    )
    return [c.name for c in cards]
