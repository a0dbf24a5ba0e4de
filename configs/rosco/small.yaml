# The size that trains on this 2-core CPU in hours (d 128, 4 blocks, 2.1 M parameters): the shipped S1 checkpoint.
preset: small
train:
  batch_size: 16
  lr: 0.0003
  max_steps: 10000
  warmup_steps: 200
  val_every: 250
  checkpoint_every: 100
  log_every: 20
  threads: 1
  curriculum_full_after: 1500   # single-pass steps first (~0.4 of a full step); the shuffled pass and rollout join after
loss:
  velocity: 0.5   # not in the paper: relative velocity error; it cut the output's jitter from 11x to 5.7x GT's
