# DECISION at the paper's size (section 4, appendices A-B): 112x112 inputs from three cameras,
# three per-intention ConvLSTM blocks (48/96/192 channels, ~3.0 GFLOP per step), TBPTT k1=5 k2=10,
# L=35, batch 36, LR = 1e-7 x 36 x 10, 200 epochs with decays at 70 and 140. Needs GPUs (torchrun).
model:
  architecture: decision
  image_size: 112
  stem_widths: [32, 48]
  block_widths: [48, 96, 192]
  head_pool: 4
  head_hidden: 256
  dropout: 0.3
  max_linear_mps: 1.0
  max_angular_radps: 1.0
training:
  sequence_length: 35
  k1: 5
  k2: 10
  batch_size: 36
  base_lr: 1.0e-7
  weight_decay: 5.0e-4
  epochs: 200
  lr_milestones: [70, 140]
  lr_gamma: 0.1
  val_fraction: 0.1
  num_workers: 4
