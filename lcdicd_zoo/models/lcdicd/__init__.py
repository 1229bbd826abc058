"""The LCD-ICD detector (the paper's method) and the map feature index it searches."""
