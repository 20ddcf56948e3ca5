# localiser_node (intentionnet_localiser): GPS / odometry localisation on the map-lite layers.
# Every parameter, its meaning and range: PARAMS in localiser_node.py; tuning defaults: LocaliserConfig.
/**:
  ros__parameters:
    utm_epsg: 32616                 # UTM zone 16N: the Northwestern campus (Evanston, IL)
    initial_layer: ''               # '' = wait for `initialpose` (RViz); or `utm` / a local map id
    initial_x: 0.0
    initial_y: 0.0
    initial_yaw: 0.0
    initial_std_m: 1.0
    site_bundle: ''                 # e.g. maps/demo_campus: no GPS within building_radius_m of its outdoors Exits
    building_radius_m: 20.0
    gps_denied_zones: ''            # "EASTING,NORTHING,RADIUS; ..." in UTM metres
    gps_enter_count: 5              # hysteresis: good fixes in a row before GPS mode
    gps_exit_count: 3               #             bad fixes in a row before odometry mode
    gps_timeout_s: 3.0
    max_horizontal_std_m: 3.0
    max_speed_mps: 2.5              # Spot walks at most 1.6 m/s: faster GPS jumps are multipath
    odometry_timeout_s: 1.0         # no odometry for this long: status ERROR, the stack stops
