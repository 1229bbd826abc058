"""The paper's baseline: k-means over the map, one autoencoder per cluster, LoC = reconstruction error."""
