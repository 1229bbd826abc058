# Learned, season-robust part feature: a small CNN trained by metric learning on the train images' proposal crops (train model=place_net), L2-normalised.
_target_: lcdicd_zoo.features.place_net.PlaceNetFeature
model: ${place_net}          # the network (conf/model/place_net.yaml, place_net.*): its module.net.input_size is the crop size
