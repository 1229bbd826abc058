# NCLT sessions: one camera's images by date, GT references by nearest pose in another session; LCD-only unless annotations are given.
_target_: lcdicd_zoo.data.convert.nclt.NCLTConverter
camera: 5                    # lb3/Cam<k> to read (1..5 face the horizon; 0 the sky)
stride: 1                    # keep every stride-th image of a session, in time order
rotate: cw                   # rotate images by 90 degrees: cw (upright, usual) | ccw | none (then copied as .tiff)
map_sessions: null           # dates forming the map, e.g. [2012-01-08] (null: the first date)
query_sessions: null         # dates whose images are queries (null: every date not in map or train)
train_sessions: []           # dates whose images train the generic AE (role train)
max_distance_m: 5.0          # a query's GT reference is the nearest map image within this distance (x, y) ...
max_yaw_deg: 30.0            # ... whose heading differs by at most this; queries without one are left out (counted)
max_time_gap_s: 0.1          # an image's pose is the ground-truth row nearest in time, at most this far off
annotations: null            # a COCO file (CVAT / Label Studio export) of changes on the converted query images; null: LCD-only
