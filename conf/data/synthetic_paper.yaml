# NCLT-like scale (the paper: 986 annotated changes, 2,959 map images): about 3,000 map images and
# 990 queries at 616x808 (half the paper's 1232x1616 portrait frames; image_width/height go up to
# 1232/1616). 459 s to generate with data.workers=2 here, 3.5 GB on disk.
# Use: `python -m lcdicd_zoo eval data=synthetic_paper data.workers=2`.
defaults: [synthetic, _self_]

preset: paper                           # preset name; names the cache folder
generator:                              # only the keys that differ from synthetic.yaml
  image_width: 616                      # output image width in pixels
  image_height: 808                     # output image height in pixels
  n_route_places: 330                   # places with queries and GT references
  n_distractor_places: 1000             # map-only places without annotations (the paper's distractors)
  n_train_places: 250                   # independent places for training the generic AE
