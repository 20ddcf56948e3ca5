"""The expert teleoperator drives held-out routes in the simulator; DART noise perturbs only what is executed."""

from __future__ import annotations

import numpy as np
import pytest

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.imitation.config import load_imitation_config
from intentionnet_eval.imitation.expert import DartConfig, DartNoise, ExpertDriver
from intentionnet_eval.imitation.runner import Job, run_job
from intentionnet_eval.imitation.worlds import heldout_worlds


@pytest.mark.parametrize('world', [0, -1], ids=['procedural', 'floorplan'])
def test_expert_completes_a_heldout_route(world):
    config = load_imitation_config(None)
    source = heldout_worlds()[world]
    result = run_job(Job(index=0, source=source, route_kind='eval', seed=11, config=config, dart_scale=0.0))
    assert result['world'] == source.name
    assert result['success'], result
    assert result['interventions'] == 0 and result['collisions'] == 0
    assert result['driven_m'] > 0.9 * result['route_length_m']
    assert result['intentions'].get('stop', 0) > 0 and result['intentions'].get('forward', 0) > 0


def test_expert_with_dart_noise_still_arrives():
    config = load_imitation_config(None)
    result = run_job(Job(index=1, source=heldout_worlds()[1], route_kind='eval', seed=5, config=config,
                         dart_scale=1.0))
    assert result['reached_goal'], result


def test_dart_noise_is_correlated_and_leaves_zero_scale_alone():
    rng = np.random.default_rng(0)
    noisy = DartNoise(DartConfig(), rng, scale=1.0)
    executed = np.array([noisy(0.8, 0.0, 0.1)[1] for _ in range(600)])
    assert 0.1 < executed.std() < 0.8
    assert np.corrcoef(executed[:-1], executed[1:])[0, 1] > 0.7   # a wander, not white noise
    assert DartNoise(DartConfig(), rng, scale=0.0)(0.5, 0.2, 0.1) == (0.5, 0.2)


def test_expert_turns_towards_the_route_and_slows_for_walls():
    route = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    open_space = ExpertDriver(route, lambda points: np.full(len(points), 5.0))
    for _ in range(30):
        v, w = open_space.command(Pose2D(2.0, 1.0, 0.0), 0.1)   # left of the route: steer right
    assert v > 0.5 and w < -0.1
    cramped = ExpertDriver(route, lambda points: np.full(len(points), 0.4))
    for _ in range(30):
        v_slow, _ = cramped.command(Pose2D(2.0, 0.0, 0.0), 0.1)
    assert v_slow < 0.6 * v
