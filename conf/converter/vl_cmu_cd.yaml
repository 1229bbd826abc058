# VL-CMU-CD street-view change pairs, raw (<video>/RGB, <video>/GT) or binary ({train,test}/{t0,t1,mask}) layout.
_target_: lcdicd_zoo.data.convert.vl_cmu_cd.VLCMUCDConverter
layout: auto                 # auto (detected from the folders) | raw | binary
min_change_class: 2          # raw GT: classes >= this are changes (classes 0 and 1 are not; C-3PO's loader counts class 1 too)
ignore_value: 255            # raw GT: this value (sky) is ignored: counted as unchanged and reported
class_names: {}              # raw GT: category names by class value, e.g. {2: barrier}; others are class_<k>
all_angles: false            # binary: also keep the rotated copies (<angle> > 0), not only the unrotated pairs
