# Keys shared by every command (benchmark, train, eval): seed, caches, where outputs go.
seed: 0                      # global seed: data sampling, tie-breaking, training (seed_everything)
cache_dir: null              # root of the model and map-feature cache (null: $LCDICD_ZOO_CACHE or ~/.cache/lcdicd_zoo); benchmarks: data.cache_dir
cache_on_mismatch: rebuild   # a cache entry whose files or inputs changed: rebuild it (after one warning line) | refuse (exit 2)
output_dir: ${hydra:runtime.output_dir}   # every file a run writes goes under here (never a chdir)

hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}          # one folder per run
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}      # sub-seconds: two sweeps never share a folder
    subdir: ${hydra.job.num}                              # one sub-folder per job of a -m sweep
  job:
    chdir: false             # outputs are written under output_dir; the working directory stays put
