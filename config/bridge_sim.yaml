# bridge_node (intentionnet_bridge), backend sim: the MuJoCo Spot on the demo campus.
# Every parameter, its meaning and range: PARAMETERS in bridge_node.py. Nodes that read the bridge's
# topics should run with use_sim_time: true (the bridge publishes /clock; its watchdog counts simulated time).
/**:
  ros__parameters:
    backend: sim
    site: maps/demo_campus          # a site bundle; or map_yaml: one floor plan (give one of the two)
    map_yaml: ''
    scenario: src/intentionnet_bridge/scenarios/demo_campus.yaml  # obstacles and pedestrians ('' = none)
    start: ''                       # LAYER:X,Y[,YAW]; '' = the roomiest place of the first floor plan
    seed: 0
    dt_s: 0.1                       # 10 Hz: one step, three images, odom, ground truth per tick
    real_time_factor: 1.0           # > 1 runs faster than real time
    image_width: 112
    image_height: 112
    gps_rate_hz: 5.0
    scan_rate_hz: 10.0              # 0 = no scan (only the DWA baseline uses it)
    watchdog_timeout_s: 0.25
    status_rate_hz: 1.0
