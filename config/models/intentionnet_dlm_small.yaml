# IntentionNet steered by DLM (no memory): camera CNN features into a switch of per-intention MLPs.
model:
  architecture: intentionnet_dlm
  image_size: 64
  stem_widths: [16, 16]
  block_widths: [32, 64]
  head_pool: 2
  head_hidden: 64
  dropout: 0.3
training:
  sequence_length: 35
  batch_size: 8
  base_lr: 2.5e-5
  epochs: 30
  lr_milestones: [20, 26]
  threads: 1                  # one thread per process: use --nproc 2 for both cores (DDP, gloo)
