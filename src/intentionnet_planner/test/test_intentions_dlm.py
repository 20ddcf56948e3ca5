"""DLM words read off A* paths in constructed L, T, zig-zag and U-turn corridors (paper 5.2, figure 6)."""

import math

import numpy as np
import pytest
from corridor_maps import corridor_map, route_on_map, words

from intentionnet_planner.intentions.dlm import leg_intentions, turn_angles, word_for_angle
from intentionnet_planner.search.config import PlannerConfig
from intentionnet_planner.search.grid_astar import PlanningError

L_CORRIDOR = [(0, 0, 20, 2), (18, 0, 20, 20)]
T_JUNCTION = [(9, 0, 11, 12), (0, 10, 20, 12)]
ZIG_ZAG = [(0, 0, 10, 2), (8, 0, 10, 12), (8, 10, 20, 12), (18, 10, 20, 22)]
U_TURN = [(0, 0, 20, 2), (18, 0, 20, 8), (0, 6, 20, 8)]


@pytest.mark.parametrize(('rectangles', 'start', 'goal', 'expected'), [
    (L_CORRIDOR, (1, 1), (19, 19), ['left', 'stop']),
    (L_CORRIDOR, (19, 19), (1, 1), ['right', 'stop']),
    (T_JUNCTION, (10, 1), (19, 11), ['right', 'stop']),
    (T_JUNCTION, (10, 1), (1, 11), ['left', 'stop']),
    (T_JUNCTION, (1, 11), (19, 11), ['stop']),
    (ZIG_ZAG, (1, 1), (19, 21), ['left', 'right', 'left', 'stop']),
    (ZIG_ZAG, (19, 21), (1, 1), ['right', 'left', 'right', 'stop']),
    (U_TURN, (1, 1), (1, 7), ['left', 'left', 'stop']),
    (U_TURN, (1, 7), (1, 1), ['right', 'right', 'stop']),
], ids=['L-left', 'L-right', 'T-right', 'T-left', 'T-straight', 'zigzag', 'zigzag-back', 'U-ccw', 'U-cw'])
def test_corridor_routes_give_the_expected_words(rectangles, start, goal, expected):
    route = route_on_map(corridor_map(rectangles), start, goal)
    assert words(route) == expected


def test_turns_sit_at_the_corners_with_radius_capped_at_five_metres():
    route = route_on_map(corridor_map(L_CORRIDOR), (1, 1), (19, 19))
    turn, stop = route.intentions
    assert math.dist(turn.position, (19, 1)) < 1.0
    assert turn.radius == 5.0  # half of the ~18 m legs is beyond the 5 m cap
    assert turn.s == pytest.approx(18.0, abs=1.0)
    assert stop.position == pytest.approx((19.05, 18.95), abs=0.2) and stop.s == pytest.approx(route.length_m)


def test_close_turns_shrink_their_radius_to_the_midpoint_between_them():
    route = route_on_map(corridor_map(U_TURN), (1, 1), (1, 7))
    first, second, _ = route.intentions
    assert 4.5 < second.s - first.s < 6.5  # the inner corners of a 6 m U, hugged by A*
    assert first.radius < 3.5 and second.radius < 3.5
    assert first.s + first.radius <= second.s - second.radius + 0.5  # the two regions do not overlap


def test_gentle_bends_stay_forward_under_the_threshold():
    control = np.array([[0, 0], [10, 0], [20, 3], [30, 3]], float)  # two bends of ~17 degrees
    assert leg_intentions('m', control, 0.0, math.radians(35), (0.0, 5.0)) == []
    turns = leg_intentions('m', control, 0.0, math.radians(10), (0.0, 5.0))
    assert [t.word for t in turns] == ['left', 'right']


def test_turn_angle_sign_follows_rep103_left_positive():
    angles = turn_angles(np.array([[0, 0], [1, 0], [1, 1], [2, 1]], float))
    np.testing.assert_allclose(angles, [math.pi / 2, -math.pi / 2])
    assert [word_for_angle(a, 0.5) for a in angles] == ['left', 'right']


def test_influence_radius_is_the_nearest_midpoint_clipped_to_its_range():
    close = np.array([[0, 0], [30, 0], [30, 4], [60, 4]], float)
    turns = leg_intentions('m', close, 0.0, math.radians(35), (0.0, 5.0))
    assert [(t.word, t.radius) for t in turns] == [('left', 2.0), ('right', 2.0)]
    assert [t.radius for t in leg_intentions('m', close, 0.0, math.radians(35), (5.0, 50.0))] == [5.0, 5.0]
    far = np.array([[0, 0], [30, 0], [30, 30]], float)
    assert [t.radius for t in leg_intentions('m', far, 0.0, math.radians(35), (0.0, 5.0))] == [5.0]
    assert [t.radius for t in leg_intentions('m', far, 0.0, math.radians(35), (5.0, 50.0))] == [15.0]


def test_close_bends_add_up_a_jog_is_forward_and_a_cut_corner_is_one_turn():
    jog = np.array([[0, 0], [30, 0], [32, 2], [60, 2]], float)
    assert leg_intentions('m', jog, 0.0, math.radians(35), (0.0, 5.0), merge_span=3.0) == []
    cut_corner = np.array([[0, 0], [30, 0], [32, 2], [32, 30]], float)
    (turn,) = leg_intentions('m', cut_corner, 10.0, math.radians(35), (0.0, 5.0), merge_span=3.0)
    assert turn.word == 'left' and turn.s == pytest.approx(10.0 + 30.0 + math.sqrt(2.0))
    assert turn.position == pytest.approx((31.0, 1.0))


def test_a_goal_in_a_wall_snaps_within_a_metre_else_is_rejected():
    grid = corridor_map(L_CORRIDOR)
    route = route_on_map(grid, (1, 1), (20.5, 19))  # half a metre into the wall beyond the corridor
    assert route.goal_xy[0] == pytest.approx(19.65, abs=0.1)
    with pytest.raises(PlanningError, match='in an obstacle'):
        route_on_map(grid, (1, 1), (24.0, 19), PlannerConfig(snap_distance_m=1.0))
