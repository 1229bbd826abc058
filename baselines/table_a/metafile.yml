Sweep: paper_table_a
Collections:
- Name: table_a
  README: baselines/table_a/README.md
Models:
- Name: table_a_epochs_scratch
  In Collection: table_a
  Config: conf/experiment/paper_table_a.yaml
  Metadata:
    Overrides: ae_baseline.budget.kind=epochs ae_baseline.budget.epochs=12 ae_baseline.init=scratch
    Training time (s):
      ae_baseline: 3367.6
    Optimiser steps:
      ae_baseline: 2376
    Run time (s): 3739.3
    Command: python benchmarks/table_a_options.py
  Results:
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      selection: gt_reference
    Metrics:
      generic, k=1, top-5% cov>=50%: 6.5126
      generic, k=5, top-5% cov>=50%: 5.042
      generic, k=10, top-5% cov>=50%: 6.3025
      generic, k=15, top-5% cov>=50%: 6.3025
      season-specific, k=1, top-5% cov>=50%: 5.8824
      season-specific, k=10, top-5% cov>=50%: 6.5126
      generic, k=1, top-10% cov>=50%: 14.916
      generic, k=5, top-10% cov>=50%: 12.8151
      generic, k=10, top-10% cov>=50%: 13.8655
      generic, k=15, top-10% cov>=50%: 12.395
      season-specific, k=1, top-10% cov>=50%: 12.605
      season-specific, k=10, top-10% cov>=50%: 11.3445
      generic, k=1, top-15% cov>=50%: 22.0588
      generic, k=5, top-15% cov>=50%: 19.3277
      generic, k=10, top-15% cov>=50%: 18.2773
      generic, k=15, top-15% cov>=50%: 16.8067
      season-specific, k=1, top-15% cov>=50%: 16.5966
      season-specific, k=10, top-15% cov>=50%: 16.3866
      generic, k=1, top-20% cov>=50%: 28.1513
      generic, k=5, top-20% cov>=50%: 25.6303
      generic, k=10, top-20% cov>=50%: 25.2101
      generic, k=15, top-20% cov>=50%: 22.479
      season-specific, k=1, top-20% cov>=50%: 23.1092
      season-specific, k=10, top-20% cov>=50%: 21.2185
      generic, k=1, top-5% cov>=25%: 17.8571
      generic, k=5, top-5% cov>=25%: 14.4958
      generic, k=10, top-5% cov>=25%: 14.7059
      generic, k=15, top-5% cov>=25%: 15.3361
      season-specific, k=1, top-5% cov>=25%: 15.3361
      season-specific, k=10, top-5% cov>=25%: 14.7059
      generic, k=1, top-10% cov>=25%: 28.5714
      generic, k=5, top-10% cov>=25%: 22.479
      generic, k=10, top-10% cov>=25%: 22.479
      generic, k=15, top-10% cov>=25%: 22.6891
      season-specific, k=1, top-10% cov>=25%: 23.5294
      season-specific, k=10, top-10% cov>=25%: 22.8992
      generic, k=1, top-15% cov>=25%: 39.2857
      generic, k=5, top-15% cov>=25%: 30.2521
      generic, k=10, top-15% cov>=25%: 29.6218
      generic, k=15, top-15% cov>=25%: 30.2521
      season-specific, k=1, top-15% cov>=25%: 33.8235
      season-specific, k=10, top-15% cov>=25%: 31.7227
      generic, k=1, top-20% cov>=25%: 51.6807
      generic, k=5, top-20% cov>=25%: 39.0756
      generic, k=10, top-20% cov>=25%: 39.2857
      generic, k=15, top-20% cov>=25%: 36.7647
      season-specific, k=1, top-20% cov>=25%: 42.8571
      season-specific, k=10, top-20% cov>=25%: 38.8655
- Name: table_a_steps24_shared120
  In Collection: table_a
  Config: conf/experiment/paper_table_a.yaml
  Metadata:
    Overrides: ae_baseline.budget.kind=steps ae_baseline.budget.steps=24 ae_baseline.init=shared
      ae_baseline.shared_budget.kind=steps ae_baseline.shared_budget.steps=120
    Training time (s):
      ae_baseline: 478.3
      ae_baseline_shared: 172.2
    Optimiser steps:
      ae_baseline: 1800
      ae_baseline_shared: 120
    Run time (s): 373.1
    Command: python benchmarks/table_a_options.py
  Results:
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      selection: gt_reference
    Metrics:
      generic, k=1, top-5% cov>=50%: 6.0924
      generic, k=5, top-5% cov>=50%: 6.0924
      generic, k=10, top-5% cov>=50%: 5.2521
      generic, k=15, top-5% cov>=50%: 6.0924
      season-specific, k=1, top-5% cov>=50%: 5.8824
      season-specific, k=10, top-5% cov>=50%: 5.042
      generic, k=1, top-10% cov>=50%: 13.8655
      generic, k=5, top-10% cov>=50%: 14.0756
      generic, k=10, top-10% cov>=50%: 12.605
      generic, k=15, top-10% cov>=50%: 13.4454
      season-specific, k=1, top-10% cov>=50%: 14.0756
      season-specific, k=10, top-10% cov>=50%: 13.6555
      generic, k=1, top-15% cov>=50%: 18.6975
      generic, k=5, top-15% cov>=50%: 21.6387
      generic, k=10, top-15% cov>=50%: 19.958
      generic, k=15, top-15% cov>=50%: 20.5882
      season-specific, k=1, top-15% cov>=50%: 19.958
      season-specific, k=10, top-15% cov>=50%: 19.1176
      generic, k=1, top-20% cov>=50%: 26.2605
      generic, k=5, top-20% cov>=50%: 27.1008
      generic, k=10, top-20% cov>=50%: 25.6303
      generic, k=15, top-20% cov>=50%: 26.0504
      season-specific, k=1, top-20% cov>=50%: 25.6303
      season-specific, k=10, top-20% cov>=50%: 25.2101
      generic, k=1, top-5% cov>=25%: 14.916
      generic, k=5, top-5% cov>=25%: 16.8067
      generic, k=10, top-5% cov>=25%: 15.5462
      generic, k=15, top-5% cov>=25%: 15.9664
      season-specific, k=1, top-5% cov>=25%: 14.7059
      season-specific, k=10, top-5% cov>=25%: 14.916
      generic, k=1, top-10% cov>=25%: 25.4202
      generic, k=5, top-10% cov>=25%: 27.3109
      generic, k=10, top-10% cov>=25%: 25.6303
      generic, k=15, top-10% cov>=25%: 27.3109
      season-specific, k=1, top-10% cov>=25%: 24.5798
      season-specific, k=10, top-10% cov>=25%: 25.4202
      generic, k=1, top-15% cov>=25%: 38.6555
      generic, k=5, top-15% cov>=25%: 36.7647
      generic, k=10, top-15% cov>=25%: 34.4538
      generic, k=15, top-15% cov>=25%: 36.5546
      season-specific, k=1, top-15% cov>=25%: 36.9748
      season-specific, k=10, top-15% cov>=25%: 36.7647
      generic, k=1, top-20% cov>=25%: 48.7395
      generic, k=5, top-20% cov>=25%: 46.0084
      generic, k=10, top-20% cov>=25%: 44.7479
      generic, k=15, top-20% cov>=25%: 44.958
      season-specific, k=1, top-20% cov>=25%: 43.4874
      season-specific, k=10, top-20% cov>=25%: 44.7479
- Name: table_a_steps36_generic
  In Collection: table_a
  Config: conf/experiment/paper_table_a.yaml
  Metadata:
    Overrides: ae_baseline.budget.kind=steps ae_baseline.budget.steps=36 ae_baseline.init=generic_ae
    Training time (s):
      ae_baseline: 2284.6
      generic_ae: 108.0
    Optimiser steps:
      ae_baseline: 2700
    Run time (s): 2577.2
    Command: python benchmarks/table_a_options.py
  Results:
  - Task: Image Change Detection
    Dataset: synthetic-default (240 queries, 476 objects)
    Protocol:
      setting: gt_viewpoint
      selection: gt_reference
    Metrics:
      generic, k=1, top-5% cov>=50%: 5.6723
      generic, k=5, top-5% cov>=50%: 6.0924
      generic, k=10, top-5% cov>=50%: 5.6723
      generic, k=15, top-5% cov>=50%: 6.9328
      season-specific, k=1, top-5% cov>=50%: 5.2521
      season-specific, k=10, top-5% cov>=50%: 5.8824
      generic, k=1, top-10% cov>=50%: 14.0756
      generic, k=5, top-10% cov>=50%: 16.1765
      generic, k=10, top-10% cov>=50%: 15.5462
      generic, k=15, top-10% cov>=50%: 15.9664
      season-specific, k=1, top-10% cov>=50%: 15.5462
      season-specific, k=10, top-10% cov>=50%: 13.2353
      generic, k=1, top-15% cov>=50%: 21.6387
      generic, k=5, top-15% cov>=50%: 20.5882
      generic, k=10, top-15% cov>=50%: 20.7983
      generic, k=15, top-15% cov>=50%: 20.5882
      season-specific, k=1, top-15% cov>=50%: 20.1681
      season-specific, k=10, top-15% cov>=50%: 20.7983
      generic, k=1, top-20% cov>=50%: 31.7227
      generic, k=5, top-20% cov>=50%: 27.521
      generic, k=10, top-20% cov>=50%: 27.9412
      generic, k=15, top-20% cov>=50%: 27.521
      season-specific, k=1, top-20% cov>=50%: 25.8403
      season-specific, k=10, top-20% cov>=50%: 27.7311
      generic, k=1, top-5% cov>=25%: 17.6471
      generic, k=5, top-5% cov>=25%: 17.0168
      generic, k=10, top-5% cov>=25%: 16.5966
      generic, k=15, top-5% cov>=25%: 16.5966
      season-specific, k=1, top-5% cov>=25%: 18.0672
      season-specific, k=10, top-5% cov>=25%: 16.5966
      generic, k=1, top-10% cov>=25%: 28.9916
      generic, k=5, top-10% cov>=25%: 28.5714
      generic, k=10, top-10% cov>=25%: 28.3613
      generic, k=15, top-10% cov>=25%: 28.5714
      season-specific, k=1, top-10% cov>=25%: 27.521
      season-specific, k=10, top-10% cov>=25%: 27.7311
      generic, k=1, top-15% cov>=25%: 40.9664
      generic, k=5, top-15% cov>=25%: 38.8655
      generic, k=10, top-15% cov>=25%: 39.4958
      generic, k=15, top-15% cov>=25%: 38.2353
      season-specific, k=1, top-15% cov>=25%: 37.1849
      season-specific, k=10, top-15% cov>=25%: 39.2857
      generic, k=1, top-20% cov>=25%: 50.6303
      generic, k=5, top-20% cov>=25%: 47.6891
      generic, k=10, top-20% cov>=25%: 45.7983
      generic, k=15, top-20% cov>=25%: 46.2185
      season-specific, k=1, top-20% cov>=25%: 45.1681
      season-specific, k=10, top-20% cov>=25%: 46.0084
