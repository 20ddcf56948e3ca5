# The whole stack on the MuJoCo Spot. Nodes start in this order, each once its ~/status is heard,
# and stop in reverse: the controller first (the mux then sends a last zero), the bridge last.
name: sim
description: Kilo-IntentionNet on the simulated Spot
startup_timeout_s: 120
stop_timeout_s: 10
nodes:
  - name: bridge
    package: intentionnet_bridge
    executable: bridge_node
    params: [config/bridge_sim.yaml]
    on_exit: stop
  - name: recorder
    package: intentionnet_bringup
    executable: bag_recorder
    parameters:
      use_sim_time: true
      topics: [camera/left/image_raw, camera/center/image_raw, camera/right/image_raw, cmd_vel,
               intention/dlm, intention/turn_round, odom, gps/fix, localisation/pose, localisation/mode,
               sim/ground_truth, plan/path, plan/exit_crossed, bridge/status, localiser/status, planner/status,
               controller/status]
    on_exit: stop
  - name: localiser
    package: intentionnet_localiser
    executable: localiser_node
    params: [config/localiser.yaml]
    parameters: {use_sim_time: true}
    on_exit: restart
    max_restarts: 3
  - name: planner
    package: intentionnet_planner
    executable: planner_node
    params: [config/planner.yaml]
    parameters: {use_sim_time: true}
    on_exit: restart
    max_restarts: 3
  - name: cmd_vel_mux
    package: intentionnet_bringup
    executable: cmd_vel_mux
    parameters: {use_sim_time: true}
    on_exit: stop
  - name: controller            # replaced by `demo --controller` (config/demo.yaml: controllers)
    package: intentionnet_controller
    executable: controller_node
    params: [config/controller.yaml]
    parameters: {use_sim_time: true}
    remappings: {cmd_vel: cmd_vel/controller}
    on_exit: restart
    max_restarts: 3
