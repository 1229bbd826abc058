# Tiny synthetic benchmark for tests and smoke runs: 96x72 images, 6 route places (12 queries,
# all 12 season pairings once), 8 distractor places in all 4 seasons (44 map images, 11 per season:
# enough for every Table A column), 3 train places; generates in about a second.
# Use: `python -m lcdicd_zoo eval data=synthetic_tiny`.
defaults: [synthetic, _self_]

preset: tiny                            # preset name; names the cache folder
generator:                              # only the keys that differ from synthetic.yaml
  image_width: 96                       # output image width in pixels
  image_height: 72                      # output image height in pixels
  n_route_places: 6                     # places with queries and GT references
  queries_per_place: 2                  # queries per route place, each a (query, reference) season pairing
  n_distractor_places: 8                # map-only places without annotations (the paper's distractors)
  distractor_sessions_per_place: 4      # sessions rendered per distractor place (1..4)
  n_train_places: 3                     # independent places for training the generic AE
