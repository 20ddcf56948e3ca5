"""Leaving the route in an episode: the route is planned again from the believed pose, as the planner node does."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.imitation.config import load_imitation_config
from intentionnet_eval.imitation.episode import Episode, EpisodeSettings, make_sim
from intentionnet_eval.imitation.expert import ExpertDriver
from intentionnet_eval.imitation.routes import RouteSampler, polyline_length
from intentionnet_eval.imitation.worlds import load_world, parse_world_spec
from intentionnet_eval.intervention import InterventionPolicy, RouteProgress
from intentionnet_planner.search.config import PlannerConfig


class Detour:
    """A 'policy' that drives its own route (by pure pursuit on the true pose) and ignores the words."""

    intention_kind = 'dlm'

    def __init__(self, sim, route_xy: np.ndarray, clearance_at):
        self.sim, self.route, self.clearance_at = sim, route_xy, clearance_at
        self.reset()

    def reset(self) -> None:
        """Back to the start of its own route."""
        self.driver = ExpertDriver(self.route, self.clearance_at)

    def step(self, images, word: str) -> tuple[float, float]:
        """Where its own route goes."""
        return self.driver.command(self.sim.ground_truth()[1], 0.1)


@pytest.fixture(scope='module')
def setting():
    """A corridor world, a sampled route, and a detour from its start to the drivable cell farthest from it."""
    config = load_imitation_config(None)
    world = load_world(parse_world_spec('corridors:1@3')[0])
    sampler = RouteSampler(world.planning_grid, config['routes']['min_clearance_m'])
    route = sampler.sample(np.random.default_rng(4), 30.0, 60.0, 1)
    cells = np.argwhere(sampler.drivable & (sampler.clearance > 0.8))
    xy = np.stack([world.planning_grid.origin[0] + (cells[:, 1] + 0.5) * 0.1,
                   world.planning_grid.origin[1] + (cells[:, 0] + 0.5) * 0.1], axis=1)
    away = np.min(np.linalg.norm(xy[:, None] - route.polyline[None, ::10], axis=2), axis=1)
    detour = sampler.route_between(tuple(route.polyline[0]), tuple(xy[int(np.argmax(away))]))
    sim = make_sim(world, {'image_width': 16, 'image_height': 16}, seed=3)
    yield config, world, sampler, route, detour, sim
    sim.close()


def drive_detour(setting, replan: bool):
    """The episode of the sampled route while Detour drives."""
    config, world, sampler, route, detour, sim = setting
    settings = dataclasses.replace(EpisodeSettings.from_config(config['episode'], config['expert'], config['dart']),
                                   driver='policy', replan=replan,
                                   intervention=InterventionPolicy(stuck_time_s=1e6, lost_time_s=0.0))
    episode = Episode(world, sim, sampler, settings, PlannerConfig(), np.random.default_rng(0))
    return episode.run(route, policy=Detour(sim, detour, sampler.clearance_at))


def test_route_between_runs_on_drivable_cells_from_the_point_to_the_goal(setting):
    _, world, sampler, route, _, _ = setting
    start, goal = route.polyline[0], route.polyline[-1]
    between = sampler.route_between(tuple(start + 0.3), tuple(goal))
    assert np.linalg.norm(between[0] - start) < 1.0 and np.linalg.norm(between[-1] - goal) < 0.2
    assert sampler.clearance_at(between).min() > 0.3
    assert polyline_length(between) >= 0.9 * np.linalg.norm(goal - start)
    far_outside = (world.planning_grid.origin[0] - 50.0, world.planning_grid.origin[1] - 50.0)
    assert sampler.route_between(far_outside, tuple(goal)) is None


def test_the_way_back_rejoins_the_route_ahead_of_the_progress_and_drives_the_rest_of_it(setting):
    config, world, sampler, route, _, sim = setting
    settings = EpisodeSettings.from_config(config['episode'], config['expert'], config['dart'])
    episode = Episode(world, sim, sampler, settings, PlannerConfig(), np.random.default_rng(0))
    course = RouteProgress(route.polyline)
    course.s = 10.0
    lost_at = Pose2D(*(route.polyline[0] + 0.5), 0.0)
    back = episode._rejoin(lost_at, course)
    assert np.linalg.norm(back[0] - route.polyline[0]) < 1.5 and np.allclose(back[-1], route.polyline[-1])
    rejoin = course.pose_at(10.0 + settings.rejoin_ahead_m)
    assert np.min(np.linalg.norm(back - [rejoin.x, rejoin.y], axis=1)) < 0.2
    assert polyline_length(back) >= route.length_m - 10.0 - settings.rejoin_ahead_m


def test_leaving_the_route_replans_from_the_believed_pose(setting):
    detour_distance = polyline_length(setting[4])
    assert detour_distance > 10.0
    replanned = drive_detour(setting, replan=True)
    assert replanned.replans >= 1 and replanned.summary()['replans'] == replanned.replans
    fixed = drive_detour(setting, replan=False)
    assert fixed.replans == 0
