"""The paper's generic autoencoder: network, training, cache recipe, ``generic_ae`` feature."""
