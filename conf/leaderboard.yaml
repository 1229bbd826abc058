# Every zoo card's method on one benchmark in one run per setting: one leaderboard table, a figure, and the index baselines/README.md.
#   python -m lcdicd_zoo leaderboard                                   # the default benchmark, both settings
#   python -m lcdicd_zoo leaderboard data=folder data.root=/path/to/benchmark
#   python -m lcdicd_zoo leaderboard leaderboard.cards=[pixel_diff,lcdicd,random] leaderboard.settings=[gt_viewpoint]
#   python -m lcdicd_zoo leaderboard leaderboard.cards=[ae_baseline] leaderboard.reuse=outputs/<earlier leaderboard run>
# Every other override (data, eval, feature, retrieval, ...) applies to every card, as on the eval command line.
defaults:
  - eval                     # the eval config: data, protocol, every method's config
  - _self_

leaderboard:
  root: baselines            # the cards' folder (relative to the working directory); each card names its method and config
  cards: null                # null: every card; else a list of card names
  settings: [simultaneous, gt_viewpoint]  # one eval run per setting, every card's method in each
  sort_by: [20, 0.5]         # rows sorted by top-X accuracy at (X, theta), best first
  write_index: null          # rewrite <root>/README.md and <root>/leaderboard.png: null = only when the run's data is the cards' own benchmark
  write_cards: null          # rewrite every card's metafile Results (one per setting) and README results from these runs: null = as write_index
  reuse: null                # a previous leaderboard run's folder: the cards not in `cards` keep their rows from it (same protocol, seed and benchmark, checked), so one card can be rerun alone
  retrieval_table:           # "retrieval x change detector": the reference-based cards rerun (simultaneous setting) with each retrieval option
    options: null            # option name -> overrides, e.g. {ae_nbnn: ['feature=generic_ae'], place_net: ['feature=place_net', 'index=exact']} (quoted on the command line); null = no table
    cards: null              # the detectors (columns): null = every card of this run whose method has a retrieval step

eval:
  n_overlays: 2              # fewer overlays: each holds every card's LoC map

hydra:
  job:
    name: leaderboard
