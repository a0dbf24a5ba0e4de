# Guidance distillation of the shipped checkpoint (docs/rosco.md, "Guidance distillation"):
#   mira train rosco --config configs/rosco/distil.yaml --distil-from models/checkpoints/rosco-s1 \
#       --init models/checkpoints/rosco-s1 --data runs/data/synth-1h --out runs/rosco/distilled
# The network and its inputs are the teacher's (models/checkpoints/rosco-s1/config.json); the student adds the
# guidance embedding.
preset: small
output_taps: [0.25, 0.5, 0.25]
frame_audio: true
audio_lookahead_frames: 12
guidance_embedding: true
# The target is deterministic (the teacher's x0, no dropout): the small network needs all of itself to match it.
dropout: 0.0
# RHPC samples 50-frame windows, and attention is causal: frames past 50 would train what is never sampled.
target_frames: 50
train:
  batch_size: 32
  lr: 0.0003
  warmup_steps: 50
  max_steps: 2400   # ~45 min at ~1 s per step (one thread, the other core busy)
  val_every: 250
  checkpoint_every: 250
  log_every: 20
  threads: 1
  ema_decay: 0.995
distillation:
  guidance: 3.0
  timing_guidance: 2.0
  anchor_fraction: 0.5
  guidance_range: [1.0, 4.0]
  timing_guidance_range: [0.0, 3.0]
  timing_shift_frames: 8
  timing_components: [dq]
  clearance: 0.5
