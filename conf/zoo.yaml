# Rerun the zoo cards' configs and rewrite their metafiles, README results and the index baselines/README.md.
#   python -m lcdicd_zoo zoo                       # every card under baselines/ (run from a source checkout)
#   python -m lcdicd_zoo zoo zoo.cards=[random]    # one card
#   python -m lcdicd_zoo zoo zoo.index_only=true   # only regenerate baselines/README.md from the metafiles
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - _self_

zoo:
  root: baselines            # the cards' folder (relative to the working directory)
  cards: null                # null: every card (a folder with metafile.yml); else a list of card names
  overrides: []              # extra Hydra overrides for every card's eval (recorded in the metafile's command)
  index_only: false          # skip the runs; rebuild the index from the metafiles as they are

hydra:
  job:
    name: zoo
