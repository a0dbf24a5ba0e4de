# The paper's ROSCO-DiT (d 256, 8 blocks, FFN 1024, dropout 0.1; 14.6 M parameters), K = 100.
preset: paper
train:
  batch_size: 16
  max_steps: 100000
  threads: 2
  bf16: true
