"""Route search on the shipped demo campus: Exit sequences, words, errors; the plan command's output."""

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from intentionnet_planner import plan_command
from intentionnet_planner.intentions.polyline import point_at
from intentionnet_planner.intentions.tracker import IntentionTracker
from intentionnet_planner.maplite import Place, load_site, parse_place, write_map_yaml
from intentionnet_planner.maplite.demo_campus import campus_latlon
from intentionnet_planner.search.config import PlannerConfig
from intentionnet_planner.search.grid_astar import NoPathError, PlanningError
from intentionnet_planner.search.route_planner import RoutePlanner

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / 'maps' / 'demo_campus'
NORTH_WALK_EAST = 'gps:{:.8f},{:.8f}'.format(*campus_latlon(100.0, 70.0))  # on North Walk, east of the Lab


@pytest.fixture(scope='module')
def site():
    return load_site(DEMO)


@pytest.fixture(scope='module')
def planner(site):
    return RoutePlanner(site, PlannerConfig())


def plan(site, planner, start: str, goal: str):
    return planner.plan(parse_place(site, start), parse_place(site, goal))


def test_upper_floor_to_the_north_walk_goes_down_the_west_stairs_and_out_the_north_door(site, planner):
    route = plan(site, planner, 'lab_l2:20,19.5', NORTH_WALK_EAST)
    assert route.layers == ['lab_l2', 'lab_l1', 'utm']
    assert route.exits == ['lab_l2_stairs_w', 'lab_l1_stairs_w', 'lab_north_door']
    assert [i.word for i in route.intentions] == ['left', 'right', 'stop']
    assert [i.layer for i in route.intentions] == ['lab_l1', 'utm', 'utm']
    kinds = [segment.kind for segment in route.segments]
    assert kinds[:4] == ['intra', 'inter_map', 'intra', 'inter_layer'] and set(kinds[4:]) == {'gps'}
    assert 150.0 < route.length_m < 165.0  # 15 m + 43 m indoors, 29 m north + 71 m east outdoors


def test_the_way_back_mirrors_the_words(site, planner):
    route = plan(site, planner, NORTH_WALK_EAST, 'lab_l2:20,19.5')
    assert route.exits == ['lab_north_door', 'lab_l1_stairs_w', 'lab_l2_stairs_w']
    assert [i.word for i in route.intentions] == ['left', 'right', 'stop']


def test_upper_floor_to_the_library_takes_the_east_stairs_and_the_linkway(site, planner):
    route = plan(site, planner, 'lab_l2:50,19.5', 'lib_l1:40,19.5')
    assert route.exits == ['lab_l2_stairs_e', 'lab_l1_stairs_e', 'lab_l1_linkway', 'lib_linkway']
    assert [i.word for i in route.intentions] == ['stop'] and route.length_m == pytest.approx(59.4, abs=1.5)


def test_segments_join_up_and_transitions_have_no_length(site, planner):
    route = plan(site, planner, 'lab_l2:20,19.5', NORTH_WALK_EAST)
    for before, after in zip(route.segments, route.segments[1:], strict=False):
        if before.layer == after.layer:
            assert np.allclose(before.polyline[-1], after.polyline[0])
    assert all(s.length_m == 0.0 for s in route.segments if s.kind in ('inter_map', 'inter_layer'))


def test_a_goal_in_a_wall_is_snapped_within_a_metre_else_rejected(site, planner):
    route = plan(site, planner, 'lab_l1:10,19.5', 'lab_l1:20,17.85')  # in the corridor's 0.3 m wall
    grid = site.local_maps['lab_l1'].grid
    assert math.dist(route.goal_xy, (20.0, 17.85)) <= 1.0 and grid.planning_free[grid.world_to_cell(*route.goal_xy)]
    with pytest.raises(PlanningError, match='in an obstacle'):
        plan(site, planner, 'lab_l1:10,19.5', 'lab_l1:65,8')  # beside the linkway, metres from any floor
    with pytest.raises(PlanningError, match='unknown map "basement"'):
        planner.plan(Place('lab_l1', 10.0, 19.5), Place('basement', 1.0, 1.0))


def test_an_unreachable_goal_is_a_no_path_error(tmp_path):
    free = np.zeros((40, 80), dtype=bool)
    free[5:35, 5:35] = True
    free[5:35, 45:75] = True  # two rooms with a wall between and no door
    write_map_yaml(tmp_path / 'floorplans', 'rooms', free, 0.1)
    manifest = {'name': 'two_rooms', 'local_maps': [{'id': 'rooms', 'map': 'floorplans/rooms.yaml'}], 'exits': []}
    (tmp_path / 'site.yaml').write_text(yaml.safe_dump(manifest))
    site = load_site(tmp_path, use_cache=False)
    with pytest.raises(NoPathError, match='not reachable'):
        RoutePlanner(site, PlannerConfig()).plan(Place('rooms', 2.0, 2.0), Place('rooms', 6.0, 2.0))


def run_plan(*argv: str) -> int:
    parser = argparse.ArgumentParser()
    plan_command.register(parser.add_subparsers())
    args = parser.parse_args(['plan', *argv])
    return args.func(args)


def test_plan_command_prints_json_and_draws_a_png(tmp_path, capsys):
    png = tmp_path / 'route.png'
    assert run_plan(str(DEMO), '--start', 'lab_l2:20,19.5', '--goal', NORTH_WALK_EAST, '--json', '--png', str(png)) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['exits'] == ['lab_l2_stairs_w', 'lab_l1_stairs_w', 'lab_north_door']
    assert [i['word'] for i in result['intentions']] == ['left', 'right', 'stop']
    assert png.stat().st_size > 10_000


def test_plan_command_fails_clearly_with_exit_1(capsys):
    assert run_plan(str(DEMO), '--start', 'lab_l2:20,19.5', '--goal', 'attic:1,1') == 1
    assert 'unknown map "attic"' in capsys.readouterr().err


def test_a_door_onto_a_path_that_runs_sideways_is_a_turn_but_stairs_are_not(site, planner):
    route = plan(site, planner, 'lab_l2:10,19.5', 'gps:42.0560,-87.6760')
    assert route.exits[-1] == 'lib_south_door'
    outdoors = route.legs[route.layers.index('utm')]
    (turn,) = [i for i in route.intentions if i.s == outdoors.s_start]
    assert turn.word == 'right' and turn.layer == 'utm'  # heading east-south-east inside, south outside
    tracker = IntentionTracker(route, PlannerConfig())
    said = [(leg.layer, tracker.update(leg.layer, *point_at(leg.control, leg.control_s, s)).word)
            for leg in route.legs for s in np.arange(0.0, leg.length_m, 0.5)]
    assert ('lib_l1', 'right') in said[said.index(('lib_l1', 'left')):]  # issued inside, before the door
    back_down = plan(site, planner, 'lab_l2:20,19.5', 'lab_l1:20,19.5')  # west to the stairs, east below
    assert [i.word for i in back_down.intentions] == ['stop']


def test_outdoor_ends_a_few_metres_apart_are_joined_straight(site, planner):
    start = Place('utm', *site.projection.to_utm(*campus_latlon(120.0, -20.0)))  # 10 m north of South Walk
    goal = Place('utm', start.x + 5.0, start.y)
    route = planner.plan(start, goal)
    assert route.length_m == pytest.approx(5.0, abs=0.01) and [i.word for i in route.intentions] == ['stop']


def test_the_library_leg_runs_down_the_middle_of_the_shelf_gap_not_along_a_shelf(site):
    from intentionnet_planner.search.centring import clearance_at

    def library_clearance(config: PlannerConfig) -> np.ndarray:
        route = RoutePlanner(site, config).plan(parse_place(site, 'lib_l1:12.0,19.0'),
                                                parse_place(site, 'lib_l1:34.0,1.5'))
        grid = site.local_maps['lib_l1'].grid
        points = np.vstack([segment.polyline for segment in route.segments])
        return clearance_at(points, grid.clearance(), grid.resolution, grid.origin)

    assert np.percentile(library_clearance(PlannerConfig(centre_clearance_m=0.0)), 10) < 0.6
    assert np.percentile(library_clearance(PlannerConfig()), 10) > 1.0
