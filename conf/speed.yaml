# Per-query cost of LCD and of ICD on top of it, for growing maps and each map index (synthetic features;
# feature extraction is not timed). One Markdown row per (D, M, index): build, memory, LCD, ICD, recall.
#   python -m lcdicd_zoo speed                                  # D in {1024, 4096}, M in {100, 1000, 10000}
#   python -m lcdicd_zoo speed speed.indexes=[exact,faiss_flat,faiss_ivf,faiss_hnsw] speed.views=10 \
#       speed.dims=[256] speed.sizes=[170000]                   # ~1M part features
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
  rank_method: count         # dense index: count | sort (identical ranks, different cost)
  distance: exact            # dense index: exact (cdist) | mm (one matmul; faster, float32 rounding at ties)
  device: cpu                # cpu | cuda
  threads: 0                 # torch CPU threads (0: torch's default)
  indexes: [dense]           # map indexes to time, conf/index/ names (dense, exact, faiss_flat, faiss_ivf, faiss_ivfpq, faiss_hnsw)
  index_overrides: {}        # per-index keys over its conf/index file, e.g. {faiss_ivf: {nlist: 1024, nprobe: 32}}
  views: 1                   # map images per place: 1 = i.i.d. features; >1 = noisy views of shared place centres
  noise: 0.5                 # std of a view's offset from its place centre (centres have std 1)

hydra:
  job:
    name: speed
