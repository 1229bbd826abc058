# Generic change pairs: t0/, t1/ and mask/ folders whose files share their stems (optional train/ images, and train/{t0,t1,mask}/ train pairs).
_target_: lcdicd_zoo.data.convert.pairs.PairsConverter
mask_rule: nonzero           # which mask pixels are changed: nonzero (> 0) | white (>= 128) | black (< 128)
category: change             # the category name of every change (the change kind is `changed`)
