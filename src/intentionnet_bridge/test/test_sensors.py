"""Odometry drift, GPS errors and the velocity model behave as configured."""

import math

import numpy as np
import pytest

from intentionnet_bridge.sim import GpsReference, SimWorld, SpotSim
from intentionnet_bridge.sim.motion import MOTION_DEFAULTS, VelocityModel
from intentionnet_bridge.sim.sensors import GPS_DEFAULTS, ODOMETRY_DEFAULTS, GpsModel, OdometryModel
from intentionnet_common.geometry import Pose2D


def _odometry(seed: int, **overrides) -> OdometryModel:
    return OdometryModel(**{**ODOMETRY_DEFAULTS, **overrides}, rng=np.random.default_rng(seed))


def test_scale_error_and_heading_bias_follow_the_model():
    model = _odometry(0, xy_noise_m_per_sqrt_m=0.0, yaw_noise_rad_per_sqrt_m=0.0, scale_error=0.02,
                      yaw_bias_rad_per_m=1e-4)
    for _ in range(100):
        model.integrate(Pose2D(0.5, 0.0, 0.0))
    assert model.distance_m == pytest.approx(50.0)
    assert model.pose.yaw == pytest.approx(1e-4 * 50.0)
    # path length along the (slightly curving) odom track is 2% long
    assert math.hypot(model.pose.x, model.pose.y) == pytest.approx(51.0, rel=1e-3)


def test_noise_grows_with_the_square_root_of_distance():
    finals = []
    for seed in range(400):
        model = _odometry(seed, scale_error=0.0, yaw_bias_rad_per_m=0.0, yaw_noise_rad_per_sqrt_m=2e-3)
        for _ in range(25):
            model.integrate(Pose2D(4.0, 0.0, 0.0))
        finals.append(model.pose.yaw)
    assert np.mean(finals) == pytest.approx(0.0, abs=3 * 2e-3 * 10 / 20)
    assert np.std(finals) == pytest.approx(2e-3 * math.sqrt(100.0), rel=0.12)


def test_defaults_drift_about_fifteen_metres_per_kilometre():
    """A straight kilometre: the paper measured ~15 m of odometry error on the Spot over 1 km routes."""
    errors = []
    for seed in range(60):
        model = _odometry(seed)
        for _ in range(1000):
            model.integrate(Pose2D(1.0, 0.0, 0.0))
        errors.append(math.hypot(model.pose.x - 1000.0, model.pose.y))
    assert 11.0 < float(np.mean(errors)) < 20.0


def test_sim_odometry_drifts_from_ground_truth(floor_plan):
    world = SimWorld.from_grid(floor_plan, seed=0)
    sim = SpotSim(world, {'odometry': {'scale_error': 0.05, 'xy_noise_m_per_sqrt_m': 0.0,
                                       'yaw_noise_rad_per_sqrt_m': 0.0, 'yaw_bias_rad_per_m': 0.0}})
    sim.reset(floor_plan.map_id, Pose2D(2.0, 6.0, 0.0))
    for _ in range(80):
        sim.step(1.0, 0.0)
    truth = sim.ground_truth()[1]
    odom, velocity = sim.odometry()
    assert odom.x == pytest.approx((truth.x - 2.0) * 1.05, rel=1e-6)
    assert velocity[0] == pytest.approx(1.05, rel=1e-3)


def test_gps_noise_outages_and_multipath():
    reference = GpsReference.flat(42.0, -87.0)
    lat, lon = reference.to_latlon(100.0, 200.0)
    assert (lat - 42.0) * 111_000 == pytest.approx(200.0, rel=0.01)
    assert (lon + 87.0) * 111_000 * math.cos(math.radians(42.0)) == pytest.approx(100.0, rel=0.01)
    config = {**GPS_DEFAULTS, 'bias_sigma_m': 0.0}
    model = GpsModel(config, np.random.default_rng(1))
    errors = []
    for _ in range(500):
        model.advance(0.2, near_building=False, indoor=False)
        fix = model.fix(reference, 0.0, 0.0, indoor=False)
        back_lat, back_lon = fix.latitude - 42.0, fix.longitude + 87.0
        errors.append((back_lat * 111_000, back_lon * 111_000 * math.cos(math.radians(42.0))))
    assert np.std(np.array(errors), axis=0) == pytest.approx([1.5, 1.5], rel=0.15)
    assert not model.fix(reference, 0.0, 0.0, indoor=True).valid
    near = GpsModel({**config, 'multipath_per_s': 0.5, 'outage_per_s': 0.2}, np.random.default_rng(2))
    readings = []
    for _ in range(600):
        near.advance(0.2, near_building=True, indoor=False)
        readings.append(near.fix(reference, 0.0, 0.0, indoor=False))
    assert any(not r.valid for r in readings) and any(r.multipath for r in readings if r.valid)


def test_velocity_model_limits_and_lags():
    model = VelocityModel(**MOTION_DEFAULTS)
    first = model.update((5.0, 0.0, 5.0), 0.1)
    assert first[0] <= MOTION_DEFAULTS['max_linear_accel_mps2'] * 0.1 + 1e-9
    for _ in range(50):
        final = model.update((5.0, 0.0, 5.0), 0.1)
    assert final[0] == pytest.approx(MOTION_DEFAULTS['max_linear_mps'])
    assert final[2] == pytest.approx(MOTION_DEFAULTS['max_angular_radps'])
    model = VelocityModel(**{**MOTION_DEFAULTS, 'max_linear_accel_mps2': 100.0})
    lagged = model.update((1.0, 0.0, 0.0), 0.1)[0]
    assert lagged == pytest.approx(1.0 - math.exp(-0.1 / MOTION_DEFAULTS['lag_s']))
