# Ceiling of every table: LoC = 1 inside the annotated changed boxes, 0 elsewhere (reads the ground truth).
_target_: lcdicd_zoo.models.sanity.detector.OracleDetector
