# Generate (or reuse from the cache) and validate a benchmark, print its summary, write a preview sheet.
#   python -m lcdicd_zoo benchmark                                  # default synthetic preset
#   python -m lcdicd_zoo benchmark data=synthetic_tiny              # seconds
#   python -m lcdicd_zoo benchmark data.export_dir=/tmp/synth_v1    # also write it as a format-v1 folder
#   python -m lcdicd_zoo benchmark data=folder data.root=/path/to/benchmark
defaults:
  - common                   # seed, output_dir, hydra run/sweep dirs
  - data: synthetic          # data group: synthetic (default preset), synthetic_tiny, synthetic_paper, folder
  - _self_

preview:
  n_queries: 8               # rows of the preview sheet (query | GT reference), evenly spread over the queries
  row_height: 200            # pixel height of each row; images are scaled to it
  file_name: preview.png     # written under output_dir

hydra:
  job:
    name: benchmark
