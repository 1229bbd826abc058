# ChangeSim warehouse sequences: Query/Query_Seq_{Train,Test}/<Warehouse>/<Seq>/ with rgb/, t0/rgb/ and change_segmentation/.
_target_: lcdicd_zoo.data.convert.changesim.ChangeSimConverter
idx2color: null              # colour table of colour-coded change maps (null: SRC/idx2color.txt); palette or grey maps need none
include_train: true          # Query_Seq_Train -> role train (queries and references) and train pairs with their change maps; false: skip it
class_names:                 # category names of the semantic class (value % 50), in ChangeSim's class order
  [background, column, pipe, wall, beam, floor, frame, fence, wire, cable, window, railing, rail, ceiling, stair,
   duct, gril, lamp, trash, shelf, door, barrel, sign, box, bag, electric_box, vehicle, ladder, canister,
   extinguisher, pallet, hand_truck]
