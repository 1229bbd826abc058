"""lcdicd_zoo: simultaneous loop-closure detection and image change detection."""

__version__ = "0.1.0"
