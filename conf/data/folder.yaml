# A benchmark on disk in format v1 (README, "Benchmark format v1"): annotations.json + images.
#   python -m lcdicd_zoo benchmark data=folder data.root=/path/to/benchmark
kind: folder
root: ???                    # the folder holding annotations.json (required)
check_images: true           # decode every image once to check it exists, decodes and has the declared size
export_dir: null             # also write a copy of the benchmark as a format-v1 folder here
