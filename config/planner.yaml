# planner_node (intentionnet_planner): map-lite planning, DLM/LPE intentions, Exit crossings.
# Defaults live in intentionnet_planner/search/config.py (PlannerConfig, NODE_PARAMETERS); this file is
# what a deployment changes. `intentionnet plan --config config/planner.yaml` reads the planning keys.
/**:
  ros__parameters:
    site: 'maps/demo_campus'        # path to the site bundle (folder or site.yaml)
    start: ''                       # start place (MAP_ID:X,Y or gps:LAT,LON) used until a localisation pose arrives
    robot_radius_m: 0.35            # inflation of the floor plans for planning
    intention_rate_hz: 10.0         # rate of intention/dlm and intention/lpe
    status_rate_hz: 1.0             # rate of ~/status
    lpe_size_px: 64                 # LPE image side in pixels: as models/lpe_sim.pt learnt from (config/imitation.yaml)
    lpe_width_m: 20.0               # LPE image side in metres
    past_path_length_m: 12.0        # how much of the walked path the LPE draws in red: about the 20 s (200 poses) of the training images
    learn_edge_weights: true        # fold the odometry length of each Exit-to-Exit walk into the site's edge weights
    replan_min_interval_s: 2.0      # at least this long between two replans caused by leaving the route
    rdp_tolerance_m: 0.75           # Ramer-Douglas-Peucker tolerance of every path before intentions are read off it
    turn_threshold_deg: 35.0        # heading change at a control point beyond which the intention is left / right
    min_influence_radius_m: 0.0     # a turn intention holds at least this far around its control point
    max_influence_radius_m: 5.0     # and at most this far (else up to the nearest midpoint; paper figure 6: 5)
    turn_merge_m: 3.0               # bends closer than this along the path add up into one turn (A* cuts corners in two)
    end_trim_m: 1.5                 # bends this close to a leg end (start, Exit, goal) are ignored: a doorway a step aside
    turn_lookahead_m: 2.0           # a turn is issued this far before its influence radius begins
    goal_radius_m: 1.0              # stop is issued within this distance of the goal along the route
    snap_distance_m: 1.0            # an end inside an obstacle moves to free space within this distance, else is rejected
    centre_clearance_m: 1.1         # floor-plan paths are pulled off the walls up to this clearance, as the training routes
    gps_access_max_m: 60.0          # a gps: place farther than this from the walking graph is rejected
    exit_reach_m: 1.0               # an Exit counts as passed within this distance of it along the route
    progress_window_m: 8.0          # progress is searched this far ahead only, so a parallel path cannot capture it
    off_route_distance_m: 3.0       # farther than this from the route on a floor plan counts as off route
    off_route_distance_gps_m: 12.0  # farther than this from the route on the GPS layer counts as off route
    off_route_updates: 20           # this many off-route poses in a row ask for a replan (~2 s at 10 Hz)
    turn_round_deg: 100.0           # left / right towards the route when it lies farther than this off the heading (180: never)
    turn_round_done_deg: 45.0       # and until it lies within this of the heading again
    turn_round_lookahead_m: 1.5     # the route point that heading is measured to lies this far ahead of the progress
