"""The node's logic without ROS: approximate sync, watchdog reasons, stride, non-finite outputs, the intention rule."""

from __future__ import annotations

import math

from intentionnet_common.intention_rule import OPERATOR_RULE, encode_rule
from intentionnet_controller.controller_core import ControllerCore
from intentionnet_controller.sync import ApproximateSync


class FakePolicy:
    """Returns queued outputs and counts resets."""

    intention_kind = 'dlm'

    def __init__(self, outputs):
        self.outputs, self.resets, self.calls = list(outputs), 0, 0

    def step(self, images, intention):
        self.calls += 1
        return self.outputs.pop(0)

    def reset(self):
        self.resets += 1


def test_sync_pairs_nearest_within_slop_and_never_reuses():
    sync = ApproximateSync(['l', 'c', 'r'], slop_s=0.02)
    assert sync.add('l', 1.000, 'l1') is None
    assert sync.add('c', 1.005, 'c1') is None
    stamp, items = sync.add('r', 1.010, 'r1')
    assert items == {'l': 'l1', 'c': 'c1', 'r': 'r1'} and stamp == 1.010
    assert sync.add('l', 1.100, 'l2') is None
    assert sync.add('c', 1.150, 'c2') is None  # 50 ms from l2: too far apart
    assert sync.add('r', 1.101, 'r2') is None  # c2 too far
    assert sync.add('c', 1.102, 'c3')[1] == {'l': 'l2', 'c': 'c3', 'r': 'r2'}


def test_core_reasons_for_zero_commands():
    policy = FakePolicy([(0.5, 0.1), (math.nan, 0.0), (0.4, 0.0)])
    core = ControllerCore(policy, camera_timeout_s=0.5, intention_timeout_s=1.0)
    assert core.on_frame((), now=0.0).reason == 'no intention yet'
    core.on_intention('forward', now=0.0)
    command = core.on_frame((), now=0.1)
    assert (command.linear, command.angular, command.reason) == (0.5, 0.1, '')
    assert core.on_frame((), now=0.2).reason == 'non-finite output' and policy.resets == 1
    assert core.on_frame((), now=2.0).reason == 'intention stale'
    core.on_intention('stop', now=2.0)
    assert core.on_frame((), now=2.1).reason == 'stop'
    assert core.watchdog(now=2.2) is None
    command = core.watchdog(now=3.0)
    assert command.reason == 'cameras stale' and command.linear == 0.0
    state, values = core.status()
    assert state == 'cameras stale' and values['override_stop'] == 1 and values['override_non-finite_output'] == 1


def test_core_runs_the_network_on_every_stride_frame_only():
    policy = FakePolicy([(0.1, 0.0), (0.2, 0.0)])
    core = ControllerCore(policy, camera_timeout_s=0.5, intention_timeout_s=0.0, frame_stride=3)
    core.on_intention('left', now=0.0)
    linears = [core.on_frame((), now=0.1 * i).linear for i in range(4)]
    assert linears == [0.1, 0.1, 0.1, 0.2] and policy.calls == 2


def test_core_does_not_drive_under_another_intention_rule_than_its_training_data():
    trained = {'max_influence_radius_m': 5.0, 'turn_threshold_deg': 30.0}
    policy = FakePolicy([(0.5, 0.1)] * 3)
    core = ControllerCore(policy, camera_timeout_s=1.0, intention_timeout_s=0.0, trained_rule=trained)
    core.on_intention('forward', 0.0)
    core.on_rule({'max_influence_radius_m': 17.0, 'turn_threshold_deg': 30.0})
    command = core.on_frame((), 0.1)
    assert (command.linear, command.angular, command.reason) == (0.0, 0.0, 'intention rule differs')
    state, values = core.status()
    assert state == 'intention rule differs' and values['rule_differences'] == 'max_influence_radius_m: 5.0 -> 17.0'
    assert policy.calls == 0
    core.on_rule(dict(trained))
    assert core.on_frame((), 0.2).linear == 0.5 and 'rule_differences' not in core.status()[1]


def test_core_without_a_recorded_rule_drives_under_any():
    core = ControllerCore(FakePolicy([(0.5, 0.1)]), camera_timeout_s=1.0, intention_timeout_s=0.0)
    core.on_intention('forward', 0.0)
    core.on_rule({'max_influence_radius_m': 17.0})
    assert core.on_frame((), 0.1).linear == 0.5


def test_core_that_requires_a_rule_waits_for_one_and_drives_an_operators():
    """At start-up the words and the latched rule arrive on separate topics: no word is driven under an unchecked
    rule, and an operator's empty rule (teleop) is one."""
    core = ControllerCore(FakePolicy([(0.5, 0.1)] * 2), camera_timeout_s=1.0, intention_timeout_s=0.0,
                          trained_rule={'turn_threshold_deg': 30.0}, rule_required=True)
    core.on_intention('forward', 0.0)
    assert core.on_frame((), 0.1).reason == 'no intention rule yet' and core.policy.calls == 0
    core.on_rule_message(encode_rule(OPERATOR_RULE))
    assert core.on_frame((), 0.2).linear == 0.5
    unrecorded = ControllerCore(FakePolicy([(0.5, 0.1)]), camera_timeout_s=1.0, intention_timeout_s=0.0,
                                rule_required=True)
    unrecorded.on_intention('forward', 0.0)
    assert unrecorded.on_frame((), 0.1).linear == 0.5


def test_core_turns_arcs_tighter_than_the_radius_on_the_spot():
    outputs = [(0.1, 0.5), (0.3, 0.5), (0.2, -0.5), (0.05, 0.0)]
    core = ControllerCore(FakePolicy(outputs), camera_timeout_s=1.0, intention_timeout_s=0.0, tight_arc_radius_m=0.5)
    core.on_intention('left', 0.0)
    commands = [core.on_frame((), 0.1 * i) for i in range(4)]
    # radii 0.2 m and 0.4 m: on the spot at the net's rate; 0.6 m and straight on: as the net says
    assert [(c.linear, c.angular) for c in commands] == [(0.0, 0.5), (0.3, 0.5), (0.0, -0.5), (0.05, 0.0)]
    untouched = ControllerCore(FakePolicy([(0.1, 0.5)]), camera_timeout_s=1.0, intention_timeout_s=0.0)
    untouched.on_intention('left', 0.0)
    assert untouched.on_frame((), 0.1).linear == 0.1


def test_core_turns_round_on_the_spot_while_the_planner_says_so():
    policy = FakePolicy([(0.4, 0.2)] * 3)
    core = ControllerCore(policy, camera_timeout_s=1.0, intention_timeout_s=0.0, turn_round_radps=0.8)
    core.on_intention('left', 0.0)
    assert core.on_frame((), 0.1).linear == 0.4
    core.on_turn_round(True)
    command = core.on_frame((), 0.2)
    assert (command.linear, command.angular, command.reason) == (0.0, 0.8, 'turning round')
    assert policy.resets == 1   # the network starts afresh once facing the route
    core.on_intention('right', 0.3)
    assert core.on_frame((), 0.3).angular == -0.8   # REP 103: right is a negative yaw rate
    assert core.status()[0] == 'turning round' and policy.calls == 1
    core.on_turn_round(False)
    assert (core.on_frame((), 0.4).linear, policy.calls) == (0.4, 2)
    left_to_the_net = ControllerCore(FakePolicy([(0.4, 0.2)]), camera_timeout_s=1.0, intention_timeout_s=0.0)
    left_to_the_net.on_intention('left', 0.0)
    left_to_the_net.on_turn_round(True)
    assert left_to_the_net.on_frame((), 0.1).linear == 0.4


def test_core_drives_an_lpe_policy_without_a_dlm_rule_even_when_its_data_recorded_one():
    """The image steers an LPE policy; the node does not even listen to intention/rule for it."""
    policy = FakePolicy([(0.4, 0.2)])
    policy.intention_kind = 'lpe'
    core = ControllerCore(policy, camera_timeout_s=1.0, intention_timeout_s=0.0,
                          trained_rule={'turn_threshold_deg': 30.0}, rule_required=True)
    core.on_intention(object(), 0.0)   # an LPE image
    assert core.on_frame((), 0.1).linear == 0.4


def test_core_turns_an_lpe_policy_round_to_the_side_of_the_planners_word():
    """An LPE image has no side: the planner's word beside it says which way the turn round goes."""
    policy = FakePolicy([(0.4, 0.2)] * 2)
    core = ControllerCore(policy, camera_timeout_s=1.0, intention_timeout_s=0.0, turn_round_radps=0.8)
    core.on_intention(object(), 0.0)   # an LPE image
    core.on_turn_round(True)
    assert core.on_frame((), 0.1).linear == 0.4   # no word yet: the network drives
    core.on_planner_word('right')
    assert (core.on_frame((), 0.2).angular, core.status()[0]) == (-0.8, 'turning round')
    core.on_turn_round(False)
    assert (core.on_frame((), 0.3).linear, policy.calls) == (0.4, 2)
