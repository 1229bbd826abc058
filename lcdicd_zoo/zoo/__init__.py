"""The zoo: cards under ``baselines/`` (:mod:`.cards`) and the leaderboard and index (:mod:`.leaderboard`)."""

from lcdicd_zoo.zoo.cards import RESULTS_END, RESULTS_START, Card, load_cards, run_card, update_card

__all__ = ["RESULTS_END", "RESULTS_START", "Card", "load_cards", "run_card", "update_card"]
