# The size that trains on this 2-core CPU in hours (d 128, 4 blocks, 2.1 M parameters): the shipped S1 checkpoint.
preset: small
# Not in the paper: causal taps over the predicted window (models/rosco/modeling.py `causal_fir`). They cut
# the shipped checkpoint's jitter 3x (mean FK acceleration 18 -> 5.9 m/s^2, GT 1.6) and FID-G 0.78 -> 0.33.
output_taps: [0.25, 0.5, 0.25]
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
  # Not in the paper (relative velocity error). Without the taps it cut the jitter ~2x but also the guided
  # BC margin (0.073 -> 0.037); the taps do the first job, so it is off.
  velocity: 0.0
