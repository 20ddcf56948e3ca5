"""The shipped simulation checkpoints load with weights_only and drive a short held-out route in closed loop."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from intentionnet_eval.imitation.config import default_config_path, load_imitation_config
from intentionnet_eval.imitation.runner import Job, run_job
from intentionnet_eval.imitation.worlds import heldout_worlds

MODELS = Path(__file__).resolve().parents[3] / 'models'
SHORT = {'min_length_m': 25.0, 'max_length_m': 45.0, 'min_turns': 1}


@pytest.fixture(scope='module')
def config() -> dict:
    """The project's imitation config with a short evaluation route."""
    torch.set_num_threads(1)
    config = load_imitation_config(default_config_path())
    config['routes']['eval'] = SHORT
    return config


@pytest.mark.parametrize('name', ['decision_sim', 'lpe_sim'])
def test_checkpoint_is_small_documented_and_loads(name):
    from intentionnet_controller import load_policy

    path = MODELS / f'{name}.pt'
    assert path.stat().st_size < 20 * 2**20
    assert (MODELS / f'{name}.md').read_text().count('held-out') >= 1
    payload = torch.load(path, weights_only=True, map_location='cpu')
    assert 'state_dict' in payload
    policy = load_policy(path)
    assert policy.image_size == 64 and policy.intention_kind == ('lpe' if name == 'lpe_sim' else 'dlm')


def test_decision_checkpoint_drives_a_short_heldout_route(config):
    # The shipped DECISION is short of the goal (see models/decision_sim.md): it must reach the goal
    # within the time limit, which a policy that cannot drive never does, with at most a few interventions.
    source = heldout_worlds()[0]
    result = run_job(Job(index=0, source=source, route_kind='eval', seed=config['evaluate']['seed'],
                         config=config, driver='policy', dart_scale=0.0, localisation='odometry',
                         policy_path=str(MODELS / 'decision_sim.pt'), fixed_appearance=True))
    assert result['reached_goal'], result
    assert result['interventions'] <= 4, result
    assert result['driven_m'] > 0.8 * result['route_length_m']


def test_the_evaluation_shapes_commands_as_the_controller_node_is_configured():
    import yaml

    node = yaml.safe_load((MODELS.parent / 'config' / 'controller.yaml').read_text())['/**']['ros__parameters']
    episode = load_imitation_config(default_config_path())['episode']
    for key in ('tight_arc_radius_m', 'turn_round_radps', 'mirror_average'):
        assert episode[key] == node[key], key


def test_the_planner_node_draws_the_lpe_images_the_lpe_checkpoint_learnt_from():
    import yaml

    node = yaml.safe_load((MODELS.parent / 'config' / 'planner.yaml').read_text())['/**']['ros__parameters']
    episode = load_imitation_config(default_config_path())['episode']
    for key in ('lpe_size_px', 'lpe_width_m'):
        assert episode[key] == node[key], key
