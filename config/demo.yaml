# `intentionnet demo` and `intentionnet navigate`: routes, controllers and how a run is judged.
site: maps/demo_campus
routes:                        # places: MAP_ID:X,Y (metres on that floor plan) or gps:LAT,LON
  short:                       # one floor, one turn: quick enough for CI
    start: 'lab_l2:10.0,19.5'
    goal: 'lab_l2:45.0,19.5'
  default:                     # down the stairs, through the linkway to the Library, out and around
    start: 'lab_l2:10.0,19.5'
    goal: 'lib_l1:35.0,5.0'
  long:                        # across the campus outdoors and back into the Lab
    start: 'lab_l2:10.0,19.5'
    goal: 'lab_l1:29.0,36.0'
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
goal_tolerance_m: 2.0
stuck_time_s: 5.0               # the paper's rule: stuck this long, or a collision, is an intervention
min_average_speed_mps: 0.2      # timeout = route length / this + margin, in simulated time
timeout_margin_s: 60.0
