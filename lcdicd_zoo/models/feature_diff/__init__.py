"""``feature_diff``: the distance between dense feature maps of the query and its reference."""
