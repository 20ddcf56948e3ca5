# Classical baselines (PID path tracker, DWA) for baseline_controller_node and the evaluation suites.
# Defaults live in intentionnet_eval/baselines/*.py; this file is what a deployment changes.
/**:
  ros__parameters:
    method: dwa                 # pid (no obstacle avoidance) | dwa (avoids what `scan` sees)
    node:
      rate_hz: 10.0
      stale_timeout_s: 0.5      # pose/scan/path older than this: publish a zero Twist
    limits:                     # the simulated Spot's velocity envelope (same scales as the learned controller)
      max_linear_mps: 1.0
      min_linear_mps: 0.0
      max_angular_radps: 1.0
      max_linear_accel: 1.0
      max_angular_accel: 2.0
    pid:
      kp: 1.6
      ki: 0.05
      kd: 0.15
      integral_limit: 1.0
      lookahead_m: 1.2
      rotate_in_place_rad: 1.0
      goal_tolerance_m: 0.5
      slow_down_m: 1.5
    dwa:
      predict_time_s: 2.0
      sim_step_s: 0.2
      linear_samples: 7
      angular_samples: 15
      lookahead_m: 2.0
      goal_tolerance_m: 0.5
      footprint_length_m: 1.1
      footprint_width_m: 0.5
      safety_margin_m: 0.15
      obstacle_range_m: 4.0
      obstacle_cell_m: 0.1
      arc_look_m: 5.0
      arc_step_m: 0.2
      probe_speed_fraction: 0.25
      room_cap_m: 5.0
      heading_weight: 1.0
      path_weight: 0.5
      clearance_weight: 1.5
      velocity_weight: 0.5
