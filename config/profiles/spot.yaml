# The whole stack on the real Spot (bridge backend spot). Same order and stop rule as sim.yaml;
# wall-clock time, no ground truth, no interventions by the software.
name: spot
description: Kilo-IntentionNet on the Boston Dynamics Spot
startup_timeout_s: 120
stop_timeout_s: 10
nodes:
  - name: bridge
    package: intentionnet_bridge
    executable: bridge_node
    params: [config/bridge_spot.yaml]
    on_exit: stop
  - name: recorder
    package: intentionnet_bringup
    executable: bag_recorder
    parameters:
      topics: [camera/left/image_raw, camera/center/image_raw, camera/right/image_raw, cmd_vel,
               intention/dlm, intention/turn_round, odom, gps/fix, localisation/pose, localisation/mode, plan/path,
               plan/exit_crossed, bridge/status, localiser/status, planner/status, controller/status]
    on_exit: stop
  - name: localiser
    package: intentionnet_localiser
    executable: localiser_node
    params: [config/localiser.yaml]
    on_exit: stop
  - name: planner
    package: intentionnet_planner
    executable: planner_node
    params: [config/planner.yaml]
    on_exit: stop
  - name: cmd_vel_mux
    package: intentionnet_bringup
    executable: cmd_vel_mux
    on_exit: stop
  - name: controller
    package: intentionnet_controller
    executable: controller_node
    params: [config/controller.yaml]
    remappings: {cmd_vel: cmd_vel/controller}
    on_exit: stop
