# Lightning Trainer settings for every model that trains (train command, and eval's train-if-missing).
# Every key goes to lightning.Trainer unchanged; add any other Trainer argument with +trainer.<key>=...
# The epoch budget is the model's (generic_ae.max_epochs, ae_baseline.budget), not a Trainer key.
accelerator: cpu             # cpu | gpu | auto
devices: 1                   # number of devices; >1 runs Lightning's DDP (strategy below)
strategy: auto               # auto | ddp | ddp_spawn | ...
max_epochs: null             # leave null: the epoch budget is the model's (generic_ae.max_epochs, ae_baseline.budget)
precision: 32-true           # 32-true | 16-mixed | bf16-mixed
fast_dev_run: false          # true: one batch per loop, nothing cached or exported (a smoke test)
deterministic: true          # deterministic kernels: same seed, same weights on CPU
log_every_n_steps: 1         # logging interval in optimizer steps (small clusters have few steps per epoch)
enable_progress_bar: true    # Lightning's progress bar
num_sanity_val_steps: 0      # skip the sanity validation pass (the data is our own)
