"""What the reference-based baselines share: the retrieval step, registration, and the detector frame."""
