# List the options of the config groups with their one-line descriptions (the first comment line of each file).
#   python -m lcdicd_zoo list                  # every component group
#   python -m lcdicd_zoo list feature          # one group (or list.group=feature)
#   python -m lcdicd_zoo list feature hydra.searchpath=[file:///path/to/my_conf]   # with your own options
defaults:
  - common                   # seed, output_dir, hydra run / sweep folders
  - override hydra/job_logging: none   # listing writes no log file
  - _self_

list:
  group: null                # a config group name (null: every component group)

hydra:
  job:
    name: list
  output_subdir: null        # listing writes nothing: no .hydra folder
  run:
    dir: .                   # and no outputs/<date> folder
