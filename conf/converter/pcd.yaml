# PCD panoramic change pairs (GSV, TSUNAMI): t0/*.jpg, t1/*.jpg and mask/*.png with changes in black.
_target_: lcdicd_zoo.data.convert.pcd.PCDConverter
subsets: [GSV, TSUNAMI]      # which subset folders to read (each must exist)
fold: null                   # 0..4: the 5-fold protocol's test fold k (2k <= index mod 10 < 2k+2) -> map/query, the rest -> train pairs; null: all pairs are map/query
