# Imitation learning in simulation: expert demonstrations, DAgger and closed-loop evaluation
# (intentionnet generate / dagger / evaluate-policy). Defaults live in
# intentionnet_eval/imitation/config.py; this file holds the values the shipped models were made with.
sim:
  image_width: 64            # the small controller's input size: rendering costs grow with pixels
  image_height: 64
# dart: DART noise (defaults in imitation/expert.py DartConfig). Its turns on the spot (spin_rate_per_s 0.02) date
# from the seventeenth session; the shipped decision_sim.pt was trained on data without them (spin_rate_per_s: 0).
episode:
  dart_scale: 1.0            # DART noise on the executed command; the clean expert command is the label
  record_lpe: true           # also record intention/lpe so the LPE-steered controller trains on the same bags
  lpe_size_px: 64
  min_speed_mps: 0.4         # an episode fails when it takes longer than length / 0.4 m/s + 20 s
  time_slack_s: 20.0
  turn_round_radps: 0.9      # as config/controller.yaml: a policy is turned round on the spot while the tracker says so
  mirror_average: false      # as config/controller.yaml: a policy's command averaged with the mirrored scene's
  expert_follows: truth      # the pose the expert follows the route from (walls are avoided at the truth either way);
                             # estimate: the drifting estimate the recorded LPE is drawn at (with --localisation odometry)
routes:
  train: {min_length_m: 30.0, max_length_m: 90.0, min_turns: 1}
  eval: {min_length_m: 100.0, max_length_m: 300.0, min_turns: 3}
  eval_floorplan: {min_length_m: 30.0, max_length_m: 150.0, min_turns: 2}
generate:
  workers: 2
  seed: 0
  localisation: truth        # tracker and LPE of the recorded episodes from the true pose (odometry: the drifting
                             # estimate; the expert drives on the truth either way)
evaluate:
  worlds: heldout
  episodes_per_world: 1
  localisation: odometry     # intentions from drifting odometry anchored at the start, as on the robot; scan: the
                             # same odometry re-anchored 10 times a second by matching the 2D scan on the map's walls
                             # (section scan_matching, defaults in intentionnet_localiser/scan_matcher.py)
  seed: 7
dagger:
  worlds: train:40@5000      # DAgger drives its own training worlds, never the held-out set
  fresh_worlds: true         # each round shifts those seeds by round x their count: new layouts
  rounds: 2
  episodes_per_round: 16
  expert_share: [0.5, 0.3, 0.2, 0.1]   # beta of rounds 1, 2, ...: the expert's command executed this share of the time
  eval_worlds: validation   # rounds are compared (and best_closed_loop.pt chosen) here; report on heldout
  eval_episodes_per_world: 3     # 36 validation routes: fewer rarely tell two rounds apart (models/decision_sim.md)
  localisation: truth        # collecting episodes' tracker and LPE from the true pose; odometry: from the drifting
                             # estimate, as the evaluation and the robot draw the LPE (the expert drives on the truth)
controller:                  # the controller training config (see config/models/decision_small.yaml)
  model:
    architecture: decision
    image_size: 64
    stem_widths: [16, 16]
    block_widths: [16, 32, 64]
    head_pool: 2
    head_hidden: 64
    dropout: 0.3
    max_linear_mps: 1.0
    max_angular_radps: 1.0
  training:                  # 64x64 DECISION is dispatch-bound on this CPU: a batch of 32 trains ~7x faster per
    sequence_length: 35      # frame than 8, and k2 = k1 (plain truncated BPTT) halves the recomputation
    k1: 5
    k2: 5
    batch_size: 32
    base_lr: 1.25e-5         # LR = 1.25e-5 x 32 x 5 = 2e-3, as config/models/decision_small.yaml
    weight_decay: 5.0e-4
    epochs: 3
    lr_milestones: [2]
    val_fraction: 0.05
    balance: {enabled: true, min_share: 0.2, ratio: 20.0}   # stop windows are rare: cap the others at 20x
    threads: 1               # one thread is faster than two on the shared, loaded CPU
  dataset:
    image_size: 64
    frame_stride: 1          # recorded at the 10 Hz control rate; the policy runs at that rate too
