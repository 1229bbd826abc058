# Per-query cost of LCD and of ICD on top of it, for growing maps (synthetic random features; feature
# extraction is not timed). Prints one Markdown row per (D, M): LCD, ICD (ranks + fusion/pool), ratio.
#   python -m lcdicd_zoo speed                                  # D in {1024, 4096}, M in {100, 1000, 10000}
#   python -m lcdicd_zoo speed speed.threads=1 speed.distance=mm speed.device=cuda
#   python -m lcdicd_zoo speed speed.dims=[64] speed.sizes=[10,100] speed.repeats=3   # seconds
# The real per-stage times of an eval run are in its metrics.json (methods.<m>.timings).
defaults:
  - common                   # seed (the random features), output_dir, hydra run / sweep folders
  - _self_

speed:
  dims: [1024, 4096]         # feature dimensions D (generic AE: 1024 at 128x128, 4096 at 256x256)
  sizes: [100, 1000, 10000]  # database sizes M (map images)
  parts: 6                   # parts per image n (grid5 = 6; other counts repeat the grid's boxes)
  hypotheses: 10             # Y, the hypotheses fused and pooled per query
  width: 320                 # query width: the LoC map is fused at this size
  height: 240                # query height
  repeats: 0                 # timed queries per cell after 2 warm-up queries (0: 30 / 10 / 5 by M)
  rank_method: count         # count | sort (identical ranks, different cost)
  distance: exact            # exact (cdist) | mm (one matmul; faster, float32 rounding at ties)
  device: cpu                # cpu | cuda
  threads: 0                 # torch CPU threads (0: torch's default)

hydra:
  job:
    name: speed
