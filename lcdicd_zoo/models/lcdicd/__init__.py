"""The LCD-ICD detector (the paper's method); the map index it searches is ``retrieval/map_index.py``."""
