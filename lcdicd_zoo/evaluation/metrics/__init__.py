"""The metrics room: what a method's answers score, beside top-X (docs/architecture.md §7).

LCD recall (:mod:`.lcd_metrics`), and one pass over the maps (:mod:`.passes`) for pixel AUROC / AP
(:mod:`.pixel_metrics`) and the field's metrics (:mod:`.field_metrics`: :mod:`.pixel_confusion`,
:mod:`.aupro`, :mod:`.box_ap`, on the thresholds of :mod:`.thresholds` and the ground truth of
:mod:`.regions`). Imports nothing from the protocol or reports rooms.
"""
