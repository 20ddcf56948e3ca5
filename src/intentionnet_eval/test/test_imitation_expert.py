"""The expert teleoperator drives held-out routes in the simulator; DART noise perturbs only what is executed."""

from __future__ import annotations

import numpy as np
import pytest

from intentionnet_common.config import ConfigError
from intentionnet_common.geometry import Pose2D
from intentionnet_eval.imitation.config import load_imitation_config
from intentionnet_eval.imitation.expert import DartConfig, DartNoise, ExpertDriver
from intentionnet_eval.imitation.runner import Job, run_job
from intentionnet_eval.imitation.worlds import heldout_worlds, parse_world_spec


@pytest.mark.parametrize('world', [0, -1], ids=['procedural', 'floorplan'])
def test_expert_completes_a_heldout_route(world):
    config = load_imitation_config(None)
    source = heldout_worlds()[world]
    result = run_job(Job(index=0, source=source, route_kind='eval', seed=11, config=config, dart_scale=0.0))
    assert result['world'] == source.name
    assert result['success'], result
    assert result['interventions'] == 0 and result['collisions'] == 0
    assert result['driven_m'] > 0.9 * result['route_length_m']
    assert result['final_goal_distance_m'] < config['episode']['goal_radius_m']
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


def test_expert_facing_away_turns_on_the_spot_at_full_rate_on_the_side_it_was_told_or_first_chose():
    route = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    open_space = lambda points: np.full(len(points), 5.0)   # noqa: E731

    def settled(driver, pose, turn_side=0.0):
        for _ in range(20):
            command = driver.command(pose, 0.1, turn_side)
        return command

    facing_away = Pose2D(2.0, 0.0, np.pi - 0.1)      # the route lies just right of straight behind
    rate = ExpertDriver(route, open_space).config.max_angular_radps
    assert settled(ExpertDriver(route, open_space), facing_away) == pytest.approx((0.0, -rate), abs=1e-3)
    assert settled(ExpertDriver(route, open_space), facing_away, 1.0) == pytest.approx((0.0, rate), abs=1e-3)
    held = ExpertDriver(route, open_space)
    settled(held, facing_away)
    _, w = settled(held, Pose2D(2.0, 0.0, -np.pi + 0.1))   # past straight behind: still turning the first way
    assert w == pytest.approx(-rate, abs=1e-3)
    v, w = settled(held, Pose2D(2.0, 0.0, 0.3))            # facing the route again: pure pursuit drives on
    assert v > 0.3 and w < 0.0


def test_dart_spins_turn_the_robot_on_the_spot_through_the_configured_angle_and_only_when_asked():
    config = DartConfig(spin_rate_per_s=0.5)
    noisy = DartNoise(config, np.random.default_rng(3), scale=1.0)
    executed = np.array([noisy(0.8, 0.0, 0.1) for _ in range(2000)])
    spinning = (executed[:, 0] == 0.0) & (np.abs(executed[:, 1]) == config.spin_radps)
    starts = np.flatnonzero(np.diff(spinning.astype(int)) == 1) + 1
    ends = np.flatnonzero(np.diff(spinning.astype(int)) == -1) + 1
    ends = ends[ends > starts[0]]
    assert len(ends) > 5
    turned = [np.abs(executed[a:b, 1]).sum() * 0.1 for a, b in zip(starts[:len(ends)], ends, strict=True)]
    assert min(turned) >= config.spin_min_rad - 0.1 and max(turned) <= config.spin_max_rad + 0.1
    calm = DartNoise(DartConfig(spin_rate_per_s=0.0), np.random.default_rng(3), scale=1.0)
    assert not any(calm(0.8, 0.0, 0.1)[0] == 0.0 for _ in range(2000))
    cramped = DartNoise(config, np.random.default_rng(3), scale=1.0)
    assert not any(cramped(0.8, 0.0, 0.1, may_spin=lambda: False)[0] == 0.0 for _ in range(2000))
    route = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    assert ExpertDriver(route, lambda points: np.full(len(points), 0.9)).room_to_turn(Pose2D(2.0, 0.0, 0.0))
    assert not ExpertDriver(route, lambda points: np.full(len(points), 0.5)).room_to_turn(Pose2D(2.0, 0.0, 0.0))
    open_space = lambda points: np.full(len(points), 5.0)   # noqa: E731
    assert not ExpertDriver(route, open_space, people_at=person_at(3.0, 1.0)).room_to_turn(Pose2D(2.0, 0.0, 0.0))
    assert ExpertDriver(route, open_space, people_at=person_at(6.0, 1.0)).room_to_turn(Pose2D(2.0, 0.0, 0.0))


def person_at(x: float, y: float, radius: float = 0.25):
    """A people_at function for one person standing at (x, y)."""
    return lambda points: np.hypot(points[:, 0] - x, points[:, 1] - y) - radius


def test_expert_gives_way_to_a_person_ahead_but_not_to_one_beside():
    route = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    open_space = lambda points: np.full(len(points), 5.0)   # noqa: E731
    speeds = {}
    for where, person in {'none': None, 'ahead': person_at(3.5, 0.0), 'close': person_at(2.6, 0.1),
                          'beside': person_at(3.5, 2.5)}.items():
        driver = ExpertDriver(route, open_space, people_at=person)
        for _ in range(40):
            v, _ = driver.command(Pose2D(2.0, 0.0, 0.0), 0.1)
        speeds[where] = v
    assert speeds['beside'] == pytest.approx(speeds['none'], abs=1e-6)
    assert speeds['ahead'] < 0.6 * speeds['none']
    assert speeds['close'] < 0.02   # right in the way: stand and let them pass


def test_expert_passes_people_walking_a_training_world_without_touching_them(monkeypatch):
    from intentionnet_eval.imitation.episode import Episode

    nearest = []
    people_at = Episode._people_at

    def watched(self, points):
        distances = people_at(self, points)
        nearest.append(float(distances.min()))
        return distances

    monkeypatch.setattr(Episode, '_people_at', watched)
    config = load_imitation_config(None)
    source = parse_world_spec('halls:1@40002')[0]
    result = run_job(Job(index=0, source=source, route_kind='train', seed=8, config=config, dart_scale=0.0))
    assert result['success'], result
    assert min(nearest) < 1.0   # the route met someone
    assert not any(event['kind'] == 'pedestrian' for event in result['interventions_log'])


def test_expert_keeps_to_the_paths_of_a_park():
    config = load_imitation_config(None)
    result = run_job(Job(index=0, source=parse_world_spec('parks:1@40006')[0], route_kind='train', seed=3,
                         config=config, dart_scale=0.0))
    assert result['success'] and result['interventions'] == 0, result   # leaving the paving would be one


def test_a_route_start_where_the_body_does_not_fit_along_the_route_is_turned_until_it_does():
    # office_e, route 84 of `generate --seed 81`: a narrow corridor where the route's own heading hits a wall.
    from intentionnet_eval.imitation.episode import _heading
    from intentionnet_eval.imitation.runner import _world_bundle, route_settings

    config = load_imitation_config(None)
    office_e = next(s for s in parse_world_spec('floorplans') if s.name == 'floorplan-office_e')
    job = Job(index=84, source=office_e, route_kind='train', seed=81, config=config,
              dart_scale=0.0)
    _, sampler, sim = _world_bundle(job)
    bounds = route_settings(job)
    route = sampler.sample(np.random.default_rng([81, 84]), bounds['min_length_m'], bounds['max_length_m'],
                           bounds['min_turns'])
    along = Pose2D(float(route.polyline[0, 0]), float(route.polyline[0, 1]), _heading(route.polyline, 0))
    assert sim.collision_at(job.source.name, along) is not None
    result = run_job(job)
    assert result['success'], result


def test_expert_keeps_the_whole_body_clear_when_a_turn_would_swing_it_into_a_wall():
    from intentionnet_eval.imitation.expert import arc_pose, body_outline

    outline = body_outline(1.1, 0.5)
    assert outline[:, 0].min() == pytest.approx(-0.55) and outline[:, 1].max() == pytest.approx(0.25)
    assert np.diff(np.sort(np.unique(outline[:, 0]))).max() <= 0.15 + 1e-9
    x, y, yaw = arc_pose(Pose2D(0.0, 0.0, 0.0), 0.5, np.pi / 2, 1.0)   # a quarter circle of radius 1/pi
    assert (x, y, yaw) == pytest.approx((1 / np.pi, 1 / np.pi, np.pi / 2))

    def wall_to_the_right(points):   # a wall along y = -0.45, just beside the body's right side
        return points[:, 1] + 0.45

    route = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    driver = ExpertDriver(route, wall_to_the_right)
    here = Pose2D(0.0, 0.0, 0.0)
    v, w = driver._clear_of_walls(here, 0.5, -0.9)     # a hard right turn would put the right front into the wall
    assert (v, w) != (0.5, -0.9)
    assert driver._swept_clearance(here, v, w) >= driver.config.body_margin_m
    assert driver._clear_of_walls(here, 0.5, 0.0) == (0.5, 0.0)   # straight on along it is fine
    assert driver._clear_of_walls(here, 0.0, 0.0) == (0.0, 0.0)   # and standing still never starts a move


def test_an_expert_following_its_believed_pose_steers_from_it_but_keeps_clear_of_walls_at_the_truth():
    route = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    on_route, believed_left = Pose2D(2.0, 0.0, 0.0), Pose2D(2.0, 1.0, 0.0)
    open_space = lambda points: np.full(len(points), 5.0)   # noqa: E731
    walled_at_truth = lambda points: np.where(np.abs(points[:, 1]) < 0.5, 0.4, 5.0)   # noqa: E731

    def settled(clearance, believed=None):
        driver = ExpertDriver(route, clearance)
        for _ in range(30):
            command = driver.command(on_route, 0.1, believed=believed)
        return command

    assert abs(settled(open_space)[1]) < 0.05
    v_open, w = settled(open_space, believed_left)
    assert w < -0.1                                        # it believes it is left of the route: steers right
    assert settled(walled_at_truth, believed_left)[0] < 0.6 * v_open   # slowed by the walls where it truly is


def test_an_expert_following_the_drifting_estimate_completes_a_training_route(tmp_path):
    path = tmp_path / 'imitation.yaml'
    path.write_text('episode: {expert_follows: estimate}\n')
    config = load_imitation_config(path)
    result = run_job(Job(index=0, source=parse_world_spec('corridors:1@3')[0], route_kind='train', seed=2,
                         config=config, dart_scale=0.0, localisation='odometry'))
    assert result['success'] and result['final_drift_m'] > 0.0, result
    path.write_text('episode: {expert_follows: odometry}\n')
    with pytest.raises(ConfigError, match=r'episode\.expert_follows'):
        load_imitation_config(path)


def test_scan_matching_keeps_the_estimate_on_the_true_pose_where_odometry_drifts():
    # The expert drives on the truth, so both runs drive the same course on the same odometry errors: only what
    # the robot believes differs.
    config = load_imitation_config(None)
    drift = {}
    for localisation in ('odometry', 'scan'):
        result = run_job(Job(index=0, source=parse_world_spec('offices:1@4')[0], route_kind='train', seed=3,
                             config=config, dart_scale=0.0, localisation=localisation))
        assert result['success'], result
        drift[localisation] = result['final_drift_m']
    assert drift['scan'] < 0.1 and drift['scan'] < 0.5 * drift['odometry'], drift



def test_a_runs_odometry_errors_do_not_depend_on_what_its_worker_drove_before():
    # Workers keep a world's simulator between runs, and which runs a worker gets depends on timing: the errors
    # must come from the run's own seed, or two evaluations of the same routes differ.
    from intentionnet_eval.imitation import runner

    config = load_imitation_config(None)
    source = parse_world_spec('corridors:1@3')[0]

    def drift(seed: int) -> float:
        return run_job(Job(index=0, source=source, route_kind='train', seed=seed, config=config, dart_scale=0.0,
                           localisation='odometry', fixed_appearance=True))['final_drift_m']

    runner._cache.clear()
    alone = drift(2)
    drift(1)
    assert runner._cache['world_key'] == source        # one look per world: the same simulator drives every run
    assert drift(2) == alone


def test_an_unknown_localisation_is_refused_by_the_episode_too():
    from intentionnet_eval.imitation.localisers import make_localiser
    from intentionnet_localiser.scan_matcher import ScanMatchConfig

    assert make_localiser('truth', None, Pose2D(0.0, 0.0, 0.0), None, ScanMatchConfig(), 0.1) is None
    with pytest.raises(ValueError, match="must be truth, odometry or scan, got 'gps'"):
        make_localiser('gps', None, Pose2D(0.0, 0.0, 0.0), None, ScanMatchConfig(), 0.1)
