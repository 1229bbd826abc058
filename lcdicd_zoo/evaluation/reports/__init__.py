"""The reports room: what an eval run writes (docs/architecture.md §7).

Result tables, the per-object CSV and the printed report (:mod:`.tables`), figures and overlays
(:mod:`.figures`), ``metrics.json`` (:mod:`.run_metrics`), an eval run's outputs in order, each by
the module that owns it (:mod:`.outputs`), and the tables that aggregate a Hydra sweep's jobs
(:mod:`.sweeps`).
"""
