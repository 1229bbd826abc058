"""Floor and ceiling of every table: the ``random`` and ``oracle`` detectors."""
