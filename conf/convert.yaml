# Convert a dataset in its native layout into a validated format-v1 benchmark folder and print its summary.
#   python -m lcdicd_zoo convert pairs /data/my_pairs /data/my_bench          # t0/ t1/ mask/ folders
#   python -m lcdicd_zoo convert pcd /data/pcd /data/pcd_fold0 converter.fold=0
#   python -m lcdicd_zoo convert nclt /data/nclt /data/nclt_lcd converter.stride=10
# The first argument picks conf/converter/<format>.yaml (its keys under converter.*); SRC and DST
# become convert.src and convert.dst.
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - converter: pairs         # the dataset format (set by the first argument of `convert`)
  - _self_

convert:
  src: ???                   # the dataset folder in its native layout (the second argument)
  dst: ???                   # the benchmark folder to write (the third argument); must not exist or be empty
  overwrite: false           # true: replace a non-empty dst
  name: null                 # info.name of the benchmark (null: <format>-<src folder name>)
  images: copy               # copy | link (symbolic links to the source files); rotated images are always written
  min_area_px: 1             # change components smaller than this many pixels are dropped (and counted)
  connectivity: 8            # mask pixels touching by an edge or a corner (8) or an edge only (4) form one change
  segmentation: rle          # rle: keep each component's mask as a COCO RLE (metrics use it); none: boxes only

hydra:
  job:
    name: convert
