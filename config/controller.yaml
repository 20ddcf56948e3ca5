# controller_node parameters (load with --ros-args --params-file config/controller.yaml).
/**:
  ros__parameters:
    checkpoint: ''                         # required: a file from `intentionnet train` (RUN/best.pt)
    device: cpu
    threads: 1                             # 1: robust when the CPU is shared (sim, planner); 0: torch default
    mirror_average: false                  # average each command with the mirrored scene's (twice the network time)
    camera_timeout_s: 0.5
    intention_timeout_s: 2.0               # 0: a DLM word stays valid until the next one
    sync_slop_s: 0.05
    frame_stride: 0                        # 0: the stride the checkpoint was trained with
    tight_arc_radius_m: 0.0                # arcs tighter than this are turned on the spot (0: as the network says)
    turn_round_radps: 0.9                  # while the planner turns the robot round: on the spot at this rate (the
                                           # expert's); 0: the network turns round (models/decision_sim.md, s18)
    require_intention_rule: true           # a checkpoint that records its DLM rule waits for intention/rule (the
                                           # planner's, or teleop's {}): no words under an unchecked rule at start
    watchdog_rate_hz: 10.0
    status_rate_hz: 1.0
