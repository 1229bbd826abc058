# Generic change pairs: two image folders and a mask folder whose files share their stems (t0/t1/mask, A/B/label or im1/im2/label detected, or named below), optional split lists list/{train,val,test}.txt, optional train/ images and train/{t0,t1,mask}/ train pairs.
_target_: lcdicd_zoo.data.convert.pairs.PairsConverter
mask_rule: nonzero           # which mask pixels are changed: nonzero (> 0) | white (>= 128) | black (< 128)
category: change             # the category name of every change (the change kind is `changed`)
t0: null                     # the earlier images' folder (e.g. A); null: detected. t0, t1, mask: all three or none
t1: null                     # the later images' folder (e.g. B)
mask: null                   # the masks' folder (e.g. label)
missing_mask: error          # a pair without its mask: error (stop) | skip (left out, counted and listed in the summary)
