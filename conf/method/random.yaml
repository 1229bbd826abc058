# Floor of every table: i.i.d. uniform noise as LoC, seeded per (seed, query id).
_target_: lcdicd_zoo.models.sanity.detector.RandomDetector
seed: ${seed}                # the run's seed; change it to see random's spread
