"""The demo campus in one world: floors stacked, portals at stairs, layer changes at doors, GPS outdoors only."""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import make_floor_plan

from intentionnet_bridge.sim import SimWorld, SpotSim, WorldError
from intentionnet_common.geometry import Pose2D
from intentionnet_planner.maplite import LocalMap, load_site

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope='module')
def site():
    return load_site(ROOT / 'maps' / 'demo_campus')


@pytest.fixture(scope='module')
def sim(site):
    scenario = ROOT / 'src' / 'intentionnet_bridge' / 'scenarios' / 'demo_campus.yaml'
    robot = SpotSim(SimWorld.from_site(site, scenario=scenario, seed=3))
    yield robot
    robot.close()


def test_layers_are_placed_by_the_site(site, sim):
    layers = sim.world.layers
    assert set(layers) == {*site.local_maps, 'utm'}
    assert {'crate', 'student', 'jogger'} <= set(sim.world.obstacles)
    assert layers['lab_l2'].z == pytest.approx(4.0) and layers['lab_l1'].z == 0.0
    # a point of lab_l1 lands where the site's map_to_utm puts it, in every layer's terms
    sim.reset('lab_l1', Pose2D(29.25, 4.0, -math.pi / 2))
    world = sim.world_pose()
    utm = layers['utm'].from_world_pose(world)
    expected = site.map_point_to_utm('lab_l1', 29.25, 4.0)
    assert (utm.x, utm.y) == pytest.approx(expected, abs=1e-6)


def test_stairs_are_portals_between_floors(sim):
    sim.reset('lab_l1', Pose2D(8.0, 19.5, math.pi))
    crossing = next(info for info in (sim.step(1.0, 0.0) for _ in range(40)) if info.portal)
    assert crossing.portal == ('lab_l1_stairs_w', 'lab_l2_stairs_w')
    layer, pose, _ = sim.ground_truth()
    assert crossing.layer == layer == 'lab_l2' and math.hypot(pose.x - 5.0, pose.y - 19.5) < 1.6
    images = sim.render()
    assert all(image.std() > 3 for image in images)


def test_a_linkway_portal_keeps_the_heading(sim):
    sim.reset('lab_l1', Pose2D(65.0, 19.5, 0.0))
    infos = [sim.step(1.0, 0.0) for _ in range(60)]
    assert [i.portal for i in infos if i.portal] == [('lab_l1_linkway', 'lib_linkway')]
    layer, pose, _ = sim.ground_truth()
    assert layer == 'lib_l1' and pose.x > 2.0 and not any(i.collision for i in infos)


def test_doors_switch_to_the_outdoor_layer_and_gps_works_outside(sim, site):
    sim.reset('lab_l1', Pose2D(29.25, 4.0, -math.pi / 2))
    assert not sim.gps_fix().valid  # indoors: no fix
    changes = [info.layer_change for info in (sim.step(1.0, 0.0) for _ in range(80)) if info.layer_change]
    assert changes == [('lab_l1', 'utm')]
    layer, pose, _ = sim.ground_truth()
    assert layer == 'utm' and pose.x > 4e5  # UTM metres on the outdoor layer
    fixes = []
    for _ in range(50):
        sim.step(0.0, 0.0)
        fixes.append(sim.gps_fix())
    valid = [f for f in fixes if f.valid]
    assert valid, 'expected GPS fixes outside'
    east, north = zip(*(site.gps_layer.projection.to_utm(f.latitude, f.longitude) for f in valid), strict=True)
    assert math.hypot(np.median(east) - pose.x, np.median(north) - pose.y) < 10.0
    # and back in through the same door
    outside = site.map_point_to_utm('lab_l1', 29.25, -3.0)
    sim.teleport('utm', Pose2D(outside[0], outside[1], math.pi / 2))
    infos = [sim.step(1.0, 0.0) for _ in range(60)]
    assert [i.layer_change for i in infos if i.layer_change] == [('utm', 'lab_l1')]
    assert not any(i.collision for i in infos) and sim.ground_truth()[0] == 'lab_l1'
    assert sim.ground_truth()[1].y > 2.0  # 5 m walked from 3 m outside the door


def test_a_robot_set_down_in_a_doorway_walks_out_through_it(sim):
    sim.reset('lib_l1', Pose2D(30.0, 5.0, 0.0))
    sim.teleport('lib_l1', Pose2D(35.0, 1.2, -math.pi / 2))  # an intervention puts it back on the route, at the door
    changes = [info.layer_change for info in (sim.step(0.5, 0.0) for _ in range(20)) if info.layer_change]
    assert changes == [('lib_l1', 'utm')]


def test_walking_along_the_wall_past_a_door_stays_indoors(sim):
    sim.reset('lib_l1', Pose2D(40.0, 1.4, math.pi))   # westwards along the south wall, through the door's disc
    infos = [sim.step(0.8, 0.0) for _ in range(100)]
    assert not any(info.layer_change for info in infos) and sim.ground_truth()[0] == 'lib_l1'
    assert sim.ground_truth()[1].x < 33.0


def test_a_site_that_cannot_be_built_fails_clearly():
    plan = make_floor_plan('solid')
    plan.free[:] = False
    site = SimpleNamespace(name='broken', local_maps={'solid': LocalMap('solid', None, None, plan)}, exits={},
                           connections=[], gps_layer=None, map_to_utm=lambda map_id: None)
    with pytest.raises(WorldError, match='map "solid" has no free cells'):
        SimWorld.from_site(site)
