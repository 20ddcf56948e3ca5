"""The controller node's parameters, apart from the node, so an evaluation can run a policy as the node would."""

from __future__ import annotations

from intentionnet_common.params import Param

PARAMS = {
    'checkpoint': Param('', 'controller checkpoint file (.pt) from `intentionnet train`', read_only=True),
    'device': Param('cpu', 'torch device for the network (cpu, cuda, cuda:1)', read_only=True),
    'threads': Param(0, 'torch CPU threads (0: torch default)', 0, 64, read_only=True),
    'mirror_average': Param(False, 'average every command with the one for the mirrored scene (flipped images, left '
                            'and right swapped; twice the network time)', read_only=True),
    'camera_timeout_s': Param(0.5, 'cameras older than this: publish zero', 0.01, 60.0),
    'intention_timeout_s': Param(2.0, 'intention older than this: publish zero (0: never stale)', 0.0, 3600.0),
    'sync_slop_s': Param(0.05, 'camera stamps farther apart than this are not one frame', 0.0, 1.0),
    'frame_stride': Param(0, 'run the network on every n-th frame (0: the stride it was trained with)', 0, 100),
    'tight_arc_radius_m': Param(0.0, 'a commanded arc tighter than this radius (m) is turned on the spot (0: never)',
                                0.0, 5.0),
    'turn_round_radps': Param(0.0, 'while the planner turns the robot round (intention/turn_round), turn on the spot '
                              'at this rate instead of running the network (0: the network turns round)', 0.0, 3.0),
    'require_intention_rule': Param(True, 'a checkpoint that records its DLM rule commands zero until intention/rule '
                                    'has arrived (the planner\'s, or {} from `intentionnet teleop`)', read_only=True),
    'watchdog_rate_hz': Param(10.0, 'rate of the staleness check and of zero commands while stale', 1.0, 100.0),
    'status_rate_hz': Param(1.0, 'rate of ~/status', 0.1, 10.0),
}
