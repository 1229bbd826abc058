"""``feature=place_net``'s network: a small CNN learned by metric learning on the train role (the
feature itself: ``features/place_net.py``)."""
