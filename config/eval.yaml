# The paper's experiments (section 6, tables 1-3, and the long-range runs of section 7).
# Defaults live in intentionnet_eval/suites/config.py; `intentionnet eval SUITE --config FILE` overrides them.
checkpoints:                    # the learned controllers under test (rows say so when a file is missing)
  dlm: models/decision_sim.pt   # DECISION, steered by DLM words
  lpe: models/lpe_sim.pt        # IntentionNet, steered by LPE images
baselines: config/baselines.yaml
controller: config/controller.yaml   # the learned rows run as the controller node runs them under this file
sim:
  dt_s: 0.1
  image_width: 64               # what the shipped checkpoints were trained on (rendered, not resized)
  image_height: 64
trial:
  goal_radius_m: 2.0            # as the demo and evaluate-policy: the planner says stop up to ~1.5 m short
  min_speed_mps: 0.2            # time limit = route length / min speed + slack
  time_slack_s: 60.0
  stuck_time_s: 5.0             # the paper: stuck for 5 s is an intervention
  stuck_radius_m: 0.3
  resume_ahead_m: 1.0
  lpe_size_px: 64
  lpe_width_m: 20.0
controllers:                    # Table 1
  tasks: [a, b, c, d, e]
  controllers: [dlm, lpe, pid, dwa]
  trials: 1
scenarios:                      # Table 2
  corridor_length_m: 70.0
  controllers: [dlm, dwa, pid]
  trials: 10
  pedestrian_attempts: 15
  bins: 5
robustness:                     # Table 3
  variants: [original, no_obstacles, scaled_1.5, scaled_1.33, hand_drawn]
  controllers: [dwa, dlm]
  skip: {dwa: [scaled_1.33]}    # as in the paper: DWA failed every scaled-1.5 trial, so 1.33 was not run
  trials: 10
long_range:                     # section 7
  site: maps/demo_campus
  routes:
    - {name: route_1, start: 'lab_l2:10.0,30.0', goal: 'gps:42.057833,-87.673581'}  # upstairs, out, across campus
    - {name: route_2, start: 'gps:42.054951,-87.673551', goal: 'lib_l1:50.0,30.0'}  # outdoors, into the library
    - {name: northwestern, osm: ../shared/data/osm/northwestern_nu.osm,    # the real OSM extract: 1.2 km outdoors
       start: 'gps:42.055008,-87.682559', goal: 'gps:42.057563,-87.673211'}
  controllers: [dlm, dwa]
  trials: 1
  off_route_m: 8.0               # straying this far from the route is an intervention too (section 7)
  odometry: {scale_error: 0.01, yaw_bias_rad_per_m: 2.0e-5}   # ~15 m of drift per km, as the paper estimated
quick:                          # --quick: a small subset that runs in CI in well under a minute
  max_route_m: 35.0
  trials: 1
  tasks: [b]
  corridor_length_m: 16.0
  pedestrian_attempts: 2
  bins: 2
  variants: [original, scaled_1.5]
  routes: [route_1]
