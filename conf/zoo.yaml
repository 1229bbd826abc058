# Rerun the zoo cards' configs and rewrite their metafiles and README results (the index is written by `leaderboard`).
#   python -m lcdicd_zoo zoo                       # every card under baselines/ (run from a source checkout)
#   python -m lcdicd_zoo zoo zoo.cards=[random]    # one card
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - _self_

zoo:
  root: baselines            # the cards' folder (relative to the working directory)
  cards: null                # null: every card (a folder with metafile.yml); else a list of card names
  overrides: []              # extra Hydra overrides for every card's eval (recorded in the metafile's command)

hydra:
  job:
    name: zoo
