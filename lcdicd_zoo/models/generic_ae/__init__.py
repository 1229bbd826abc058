"""The paper's generic autoencoder: network, training, cache recipe (feature: ``features/generic_ae.py``)."""
