"""``feature=place_net``: a learned, season-robust part feature (a small CNN, metric learning, train role)."""
