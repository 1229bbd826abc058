"""``python -m lcdicd_zoo zoo``: rerun the zoo cards and rewrite their numbers (index: ``leaderboard``)."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from lcdicd_zoo.errors import UserError
from lcdicd_zoo.schema import validate
from lcdicd_zoo.zoo import load_cards, run_card, update_card
from lcdicd_zoo.zoo.cards import eval_command


def run(cfg: DictConfig) -> list[str]:
    """Rerun each card and rewrite it; a card whose run fails is reported in one line and left as it
    was (exit 0 when another card ran). Returns the names of the cards rewritten."""
    validate("zoo", cfg)
    root = Path(cfg.zoo.root).expanduser()
    names = list(cfg.zoo.cards) if cfg.zoo.cards is not None else None
    overrides = [str(o) for o in cfg.zoo.overrides]
    cards = load_cards(root, names)
    refused: dict[str, str] = {}
    for card in cards:
        try:  # a card that cannot run here does not stop the others (its card is left as it was)
            metrics = run_card(card, overrides, Path(cfg.output_dir) / card.name)
        except UserError as exc:
            refused[card.name] = str(exc).splitlines()[0]
            print(f"{card.name}: not updated: {refused[card.name]}")
            continue
        command = " ".join(eval_command(card, overrides))
        update_card(card, [metrics], command, float(metrics["eval_s"]), key=card.method)
        print(f"{card.name}: {card.folder / 'metafile.yml'} updated")
    if len(refused) == len(cards):
        raise UserError(f"zoo: no card ran: {'; '.join(f'{n}: {why}' for n, why in refused.items())}")
    print(
        f"index: `python -m lcdicd_zoo leaderboard` rewrites {root / 'README.md'} from one run of all cards"
    )
    return [c.name for c in cards if c.name not in refused]
