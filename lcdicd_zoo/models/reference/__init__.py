"""What the reference-based baselines share: the detector frame (retrieval step and registration: their
own role folders, ``retrieval/reference.py`` and ``registration/``)."""
