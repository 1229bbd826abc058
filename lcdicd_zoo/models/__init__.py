"""LightningModules of the zoo, each a thin wrapper over a plain ``nn.Module`` in ``torch_model.py``."""
