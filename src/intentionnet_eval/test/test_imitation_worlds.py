"""Procedural worlds, the held-out set and route sampling."""

from __future__ import annotations

import numpy as np
import pytest

from intentionnet_eval.imitation.config import load_imitation_config
from intentionnet_eval.imitation.routes import RouteSampler, count_turns, polyline_length
from intentionnet_eval.imitation.runner import Job, route_settings
from intentionnet_eval.imitation.worlds import (
    HELDOUT_BUILDING_MAPS,
    HELDOUT_SEED_BASE,
    KINDS,
    TRAINING_FLOORPLANS,
    VALIDATION_SEED_BASE,
    WorldError,
    default_occupancy_root,
    draw_world,
    heldout_worlds,
    load_world,
    parse_world_spec,
)


def test_world_specs_cover_kinds_and_keep_heldout_apart():
    sources = parse_world_spec('train:10@3, halls:2')
    assert [s.kind for s in sources[:5]] == [KINDS[(3 + i) % len(KINDS)] for i in range(5)]
    assert [s.seed for s in sources] == [*range(3, 13), 0, 1]
    assert not any(s.heldout for s in sources)
    heldout = parse_world_spec('heldout')
    assert all(s.heldout for s in heldout)
    assert {s.name for s in heldout} >= {'floorplan-willow-full-0.05', 'floorplan-office_a', 'floorplan-lab_ipa'}
    assert parse_world_spec('heldout:2') == heldout[:2]
    with pytest.raises(WorldError, match='seeds in'):
        parse_world_spec(f'corridors:5@{HELDOUT_SEED_BASE - 2}')
    with pytest.raises(WorldError, match='unknown kind'):
        parse_world_spec('castles:3')
    with pytest.raises(WorldError, match='not found'):
        parse_world_spec('/nowhere/map.yaml')


def test_training_floor_plans_are_other_buildings_than_the_heldout_ones():
    plans = parse_world_spec('floorplans')
    assert len(plans) == len(TRAINING_FLOORPLANS) and not any(s.heldout for s in plans)
    assert parse_world_spec('floorplans:2') == plans[:2]
    heldout_names = {s.name for s in heldout_worlds()}
    assert not heldout_names & {s.name for s in plans}
    # Another map of a held-out building, named by its path, is held out too.
    same_building = default_occupancy_root() / HELDOUT_BUILDING_MAPS[0]
    assert parse_world_spec(str(same_building))[0].heldout
    with pytest.raises(WorldError, match='floorplans'):
        parse_world_spec('floorplans:zero')


def test_validation_worlds_are_neither_training_nor_heldout_and_dagger_cannot_drive_them():
    validation = parse_world_spec('validation')
    assert len(validation) == 12 and all(s.evaluation_only and not s.heldout for s in validation)
    assert parse_world_spec('validation:3') == validation[:3]
    names = {s.name for s in validation}
    assert not names & {s.name for s in heldout_worlds()}
    assert not names & {s.name for s in parse_world_spec('floorplans')}
    assert all(s.evaluation_only for s in heldout_worlds())
    assert not any(s.evaluation_only for s in parse_world_spec('train:20@5000, floorplans'))
    with pytest.raises(WorldError, match='seeds in'):
        parse_world_spec(f'train:5@{VALIDATION_SEED_BASE - 2}')
    config = load_imitation_config(None)
    for index, source in enumerate(validation):   # every validation world has an evaluation route
        job = Job(index=index, source=source, route_kind='eval', seed=7, config=config)
        world = load_world(source)
        clearance = config['routes']['floorplan_min_clearance_m' if source.map_yaml else 'min_clearance_m']
        bounds = route_settings(job)
        RouteSampler(world.planning_grid, clearance).sample(np.random.default_rng([7, index]), bounds['min_length_m'],
                                                           bounds['max_length_m'], bounds['min_turns'])


def test_worlds_are_reproducible_and_differ_by_seed():
    a, b, c = draw_world('offices', 4), draw_world('offices', 4), draw_world('offices', 5)
    assert np.array_equal(a.free, b.free) and a.obstacles == b.obstacles
    assert a.free.shape != c.free.shape or not np.array_equal(a.free, c.free)
    assert a.free[0].sum() == 0 and a.free[:, -1].sum() == 0   # closed border
    assert len(a.junctions) >= 1


def test_furniture_is_in_the_planning_grid_only():
    world = load_world(parse_world_spec('halls:1@2')[0])
    assert world.scenario['obstacles']
    blocked_by_furniture = world.grid.free & ~world.planning_grid.free
    assert blocked_by_furniture.sum() > 0


def test_routes_respect_length_turns_and_clearance():
    world = load_world(heldout_worlds()[0])
    sampler = RouteSampler(world.planning_grid)
    route = sampler.sample(np.random.default_rng(3), 100.0, 300.0, 3)
    assert 100.0 <= route.length_m <= 300.0 and route.turns >= 3
    assert abs(polyline_length(route.polyline) - route.length_m) < 1e-6
    assert sampler.clearance_at(route.polyline).min() > 0.45   # relaxed towards corridor centres, off the walls


def test_turns_of_simple_polylines():
    straight = np.stack([np.linspace(0, 20, 81), np.zeros(81)], 1)
    corner = np.vstack([straight, np.stack([np.full(40, 20.0), np.linspace(0.25, 10, 40)], 1)])
    assert count_turns(straight) == 0
    assert count_turns(corner) == 1


def test_training_worlds_have_people_walking_corridors_and_heldout_worlds_none():
    a, b = draw_world('footpaths', 40003), draw_world('footpaths', 40003)
    assert a.pedestrians and a.pedestrians == b.pedestrians
    world = load_world(parse_world_spec('footpaths:1@40003')[0])
    assert world.scenario['pedestrians'] == a.pedestrians
    for person in a.pedestrians:
        lane = np.linspace(*np.array(person['path']), 20)
        assert RouteSampler(world.planning_grid, 0.0).clearance_at(lane).min() > 0.25   # touching no wall or furniture
        assert 0.5 <= person['speed'] <= 1.1
    heldout = load_world(parse_world_spec('heldout:1')[0])
    assert heldout.scenario['pedestrians'] == [] and draw_world(heldout.source.kind, heldout.source.seed).pedestrians


def test_parks_are_paths_on_open_ground_with_buildings_kept_off_them():
    import cv2

    from intentionnet_eval.imitation.worlds import BUILDING_GAP_M, RESOLUTION_M

    layout = draw_world('parks', 40005)
    buildings = ~layout.free
    buildings[[0, -1], :] = buildings[:, [0, -1]] = False   # the fence round the park
    assert layout.walkways.mean() > 0.1 and buildings.any()
    from_path = cv2.distanceTransform((~layout.walkways).astype(np.uint8), cv2.DIST_L2, 5) * RESOLUTION_M
    assert from_path[buildings].min() >= BUILDING_GAP_M - RESOLUTION_M
    world = load_world(parse_world_spec('parks:1@40005')[0])
    assert np.array_equal(world.walkways, layout.walkways)
    assert not (world.planning_grid.free & ~layout.walkways).any()   # routes keep to the paths
    assert world.grid.free.mean() > 0.9                              # but nothing stops a robot leaving them
    assert [s.name for s in parse_world_spec('heldout-parks:2')] == ['parks-1000010', 'parks-1000011']
    assert not any(s.kind == 'parks' for s in parse_world_spec('heldout'))
    assert 'parks' in {s.kind for s in parse_world_spec('train:6')}
