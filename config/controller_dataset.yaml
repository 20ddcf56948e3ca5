# `intentionnet dataset build --config config/controller_dataset.yaml BAG... --out DIR`
# (these are the built-in defaults, written out to be edited).
dataset:
  topics:
    left: camera/left/image_raw
    center: camera/center/image_raw
    right: camera/right/image_raw
    cmd_vel: cmd_vel
    intention: intention/dlm
    lpe: ''                 # intention/lpe to store LPE images too (for intentionnet_lpe)
  image_size: 112           # cached frame size; training resizes if the model's differs
  frame_stride: 3           # every third synchronised frame (the paper)
  sync_slop_s: 0.05
  max_label_delay_s: 0.5    # label = the first cmd_vel within this after the frame
  max_gap_s: 0.5            # a longer gap starts a new sequence
  min_sequence_frames: 10
  intentions: [forward, left, right, stop]
