"""The planner session (what the node runs): goals before poses, replans off route, crossings, learned weights."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from intentionnet_common.geometry import Pose2D
from intentionnet_planner.intentions.session import PlannerSession
from intentionnet_planner.maplite import Place, load_site
from intentionnet_planner.search.config import PlannerConfig

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / 'maps' / 'demo_campus'


@pytest.fixture(scope='module')
def site():
    return load_site(DEMO)


def walk_leg(session: PlannerSession, leg, step: float = 0.5) -> list:
    """Feed poses along a leg's path, heading along it; the updates that came back."""
    s_at = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(leg.path, axis=0).T))])
    updates = []
    for s in np.arange(0.0, s_at[-1] + step, step):
        x, y = np.interp(s, s_at, leg.path[:, 0]), np.interp(s, s_at, leg.path[:, 1])
        ahead = np.interp(min(s + 0.5, s_at[-1]), s_at, leg.path[:, 0]), np.interp(min(s + 0.5, s_at[-1]), s_at,
                                                                                     leg.path[:, 1])
        updates.append(session.update_pose(leg.layer, Pose2D(x, y, math.atan2(ahead[1] - y, ahead[0] - x))))
    return updates


def test_a_goal_before_any_pose_is_planned_from_the_first_pose(site):
    session = PlannerSession(site, PlannerConfig())
    assert session.set_goal(Place('lab_l1', 29.25, 30.0)) is None and session.word == 'stop'
    session.update_pose('lab_l1', Pose2D(10.0, 19.5, 0.0))
    assert session.route is not None and session.route.layers == ['lab_l1']
    assert session.word == 'forward' and session.replans == 1


def test_leaving_the_route_asks_for_a_replan_that_starts_where_the_robot_is(site):
    config = PlannerConfig(off_route_updates=3)
    session = PlannerSession(site, config)
    session.update_pose('lab_l1', Pose2D(10.0, 19.5, 0.0))
    session.set_goal(Place('lab_l1', 50.0, 19.5))
    flags = [session.update_pose('lab_l1', Pose2D(12.0, 10.0, 0.0)).off_route for _ in range(3)]  # in a room
    assert flags == [False, False, True]
    route = session.replan()
    assert math.dist(route.legs[0].control[0], (12.0, 10.0)) < 0.5 and session.replans == 2
    assert not session.update_pose('lab_l1', Pose2D(12.0, 10.0, 0.0)).off_route
    (x0, y0), (x1, y1) = route.legs[0].control[:2]
    away = math.atan2(y0 - y1, x0 - x1)     # the way out of the room lies behind the robot: it is told to turn round
    session.update_pose('lab_l1', Pose2D(12.0, 10.0, away))
    assert session.word in ('left', 'right') and session.status_values()['turning_round']


def test_walking_the_route_crosses_exits_in_order_and_learns_the_exit_to_exit_distance(site, tmp_path):
    copy = tmp_path / 'demo'
    shutil.copytree(DEMO, copy, ignore=shutil.ignore_patterns('edge_weights.yaml'))  # this checkout's walks stay out
    site = load_site(copy)
    session = PlannerSession(site, PlannerConfig(), learn_edge_weights=True)
    session.update_pose('lab_l2', Pose2D(20.0, 19.5, math.pi))
    session.set_goal(Place('lib_l1', 40.0, 19.5))
    crossings = []
    for leg in session.route.legs:
        crossings += [u.crossing for u in walk_leg(session, leg) if u.crossing]
    assert [(c['exit'], c['layer']) for c in crossings] == [('lab_l1_stairs_e', 'lab_l1'), ('lib_linkway', 'lib_l1')]
    assert session.word == 'stop' and session.status_values()['exit_crossed'] == 'lib_linkway'
    ((a, b, walked),) = session.learned
    assert {a, b} == {'lab_l1_stairs_e', 'lab_l1_linkway'}
    assert walked == pytest.approx(site.connectivity.edges[a, b]['astar_m'], abs=2.0)
    assert (copy / 'edge_weights.yaml').is_file() and load_site(copy).connectivity.edges[a, b]['walks'] == 1


def test_the_past_path_is_trimmed_and_restarts_on_a_new_layer(site):
    session = PlannerSession(site, PlannerConfig(), past_path_length_m=5.0)
    for x in np.arange(5.0, 20.0, 0.25):
        session.update_pose('lab_l1', Pose2D(x, 19.5, 0.0))
    length = float(np.hypot(*np.diff(np.array(session.past), axis=0).T).sum())
    assert 4.5 <= length <= 5.0
    session.update_pose('lab_l2', Pose2D(10.0, 19.5, 0.0))
    assert list(session.past) == [(10.0, 19.5)]
    image = session.lpe(112, 20.0)
    assert image.shape == (112, 112, 3)
