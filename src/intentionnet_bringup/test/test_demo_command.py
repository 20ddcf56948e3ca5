"""The demo names the checkpoint that drives, since one controller node runs DECISION and LPE files alike."""

from intentionnet_bringup.demo_command import _describe_controller


def test_a_learned_controller_is_named_with_its_checkpoint():
    choice = {'package': 'intentionnet_controller', 'parameters': {'checkpoint': '/repo/models/lpe_sim.pt'}}
    assert _describe_controller('decision', choice) == 'decision (lpe_sim.pt)'


def test_a_baseline_is_named_alone():
    assert _describe_controller('pid', {'parameters': {'method': 'pid'}}) == 'pid'
