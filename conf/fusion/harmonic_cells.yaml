# harmonic (conf/fusion/harmonic.yaml) sharpened per pixel by the matched parts' per-cell feature distance (docs/architecture.md §6.16);
# needs a feature with a cell layout (generic_ae, thumbnail). python -m lcdicd_zoo eval fusion=harmonic_cells
_target_: lcdicd_zoo.fusion.pixel_cue.CellCueFusion
base: {_target_: lcdicd_zoo.fusion.rank_fusion.HarmonicFusion}   # the box rule whose ranks are sharpened
weight: 1.0                  # LoC * (1 + weight * cue / max cue); 0 = the base rule
