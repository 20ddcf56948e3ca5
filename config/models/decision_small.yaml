# A DECISION that learns on a 2-core CPU in minutes: 64x64 inputs, narrow blocks (~0.11 GFLOP per step).
# Same equations, routing, TBPTT and augmentations as the paper size; a larger base LR because the batch is
# small and the run short (LR = 2.5e-5 x 8 x 10 = 2e-3).
model:
  architecture: decision
  image_size: 64
  stem_widths: [16, 16]
  block_widths: [16, 32, 64]
  head_pool: 2
  head_hidden: 64
  dropout: 0.3
training:
  sequence_length: 35
  k1: 5
  k2: 10
  batch_size: 8
  base_lr: 2.5e-5
  weight_decay: 5.0e-4
  epochs: 30
  lr_milestones: [20, 26]
  lr_gamma: 0.1
  val_fraction: 0.1
  threads: 1                  # one thread per process: use --nproc 2 for both cores (DDP, gloo)
