# Per-query cost of LCD and of ICD on top of it, for growing maps (synthetic random features).
#   python -m lcdicd_zoo bench                                  # D in {1024, 4096}, M in {100, 1000, 10000}
#   python -m lcdicd_zoo bench bench.threads=1 bench.distance=mm bench.device=cuda
# The real per-stage times of an eval run are in its metrics.json (methods.<m>.timings).
defaults:
  - common
  - _self_

bench:
  dims: [1024, 4096]         # feature dimensions D (generic AE: 1024 at 128x128, 4096 at 256x256)
  sizes: [100, 1000, 10000]  # database sizes M (map images)
  parts: 6                   # parts per image (grid5)
  hypotheses: 10             # Y
  width: 320                 # query width: the LoC map is fused at this size
  height: 240                # query height
  repeats: 0                 # timed queries per cell (0: 30 / 10 / 5 by M)
  rank_method: count         # count | sort
  distance: exact            # exact (cdist) | mm (one matmul)
  device: cpu                # cpu | cuda
  threads: 0                 # torch CPU threads (0: torch's default)

hydra:
  job:
    name: bench
