"""The subcommands of ``python -m lcdicd_zoo``; each ``run(cfg)`` takes the composed Hydra config."""
