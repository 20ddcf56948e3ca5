# `intentionnet demo` and `intentionnet navigate`: routes, controllers and how a run is judged.
site: maps/demo_campus
routes:                        # places: MAP_ID:X,Y (metres on that floor plan) or gps:LAT,LON
  short:                       # 29 m on the Lab's upper floor, one left turn: quick enough for CI
    start: 'lab_l2:12.0,19.5'
    goal: 'lab_l2:29.3,33.0'
  default:                     # 367 m: down the stairs, through the linkway and the Library, out of its
    start: 'lab_l2:10.0,19.5'  # south door and along the footpaths to the building in the south-east
    goal: 'gps:42.0557817,-87.6749616'
  long:                        # 568 m: the same start to the far south-east corner of the campus
    start: 'lab_l2:10.0,19.5'
    goal: 'gps:42.0549613,-87.6735631'
controllers:
  decision:
    package: intentionnet_controller
    executable: controller_node
    params: [config/controller.yaml]
    parameters: {checkpoint: models/decision_sim.pt}
  pid:
    package: intentionnet_eval
    executable: baseline_controller_node
    params: [config/baselines.yaml]
    parameters: {method: pid}
  dwa:
    package: intentionnet_eval
    executable: baseline_controller_node
    params: [config/baselines.yaml]
    parameters: {method: dwa}
real_time_factor: 1.0
goal_tolerance_m: 2.0           # reached within this of the goal, in sight of it (as the evaluation)
stuck_time_s: 5.0               # the paper's rule: stuck this long, or a collision, is an intervention
lost_time_s: 30.0               # and, as an operator would, looping this long without 2 m of progress
lost_progress_m: 2.0            # along the route (then the robot is led lost_resume_ahead_m on)
lost_resume_ahead_m: 5.0
min_average_speed_mps: 0.2      # timeout = route length / this + margin, in simulated time
timeout_margin_s: 60.0
