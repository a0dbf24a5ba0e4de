# A minutes-scale ROSCO for tests and smoke runs: the real pipeline at toy size.
preset: small
d_model: 64
n_blocks: 2
n_heads: 2
ffn_dim: 128
target_frames: 50
train:
  batch_size: 4
  max_steps: 30
  warmup_steps: 5
  val_every: 15
  checkpoint_every: 15
  log_every: 5
