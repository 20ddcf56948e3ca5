"""UTM projection, fix grading and GPS-denied zones."""

from __future__ import annotations

import math

import pytest
from pyproj import Geod

from intentionnet_localiser.gps import (
    GOOD,
    JUMP,
    NO_FIX,
    POOR_COVARIANCE,
    UNKNOWN_COVARIANCE,
    FixGate,
    GpsFix,
    UtmProjector,
    denied_zones_from_site,
    horizontal_std,
    parse_denied_zones,
)


def test_projection_keeps_utm_invariants_on_the_northwestern_campus():
    projector = UtmProjector(32616)
    assert projector.to_utm(0.0, -87.0) == pytest.approx((500_000.0, 0.0), abs=1e-6)  # zone 16's central meridian
    assert projector.to_utm(42.0565, -87.0)[0] == pytest.approx(500_000.0, abs=1e-6)
    # 100 m on the ground (geodesic) is 100 m times the scale factor k = 0.9996 (1 + E'^2 / 2R^2) on the grid.
    start = (42.0565, -87.6753)
    lon, lat, _ = Geod(ellps='WGS84').fwd(start[1], start[0], 60.0, 100.0)
    (e0, n0), (e1, n1) = projector.to_utm(*start), projector.to_utm(lat, lon)
    scale = 0.9996 * (1.0 + (e0 - 500_000.0) ** 2 / (2.0 * 6_371_000.0 ** 2))
    assert math.hypot(e1 - e0, n1 - n0) == pytest.approx(100.0 * scale, abs=1e-3)


@pytest.mark.parametrize('epsg', [4326, 3857, 32661, 999_999])
def test_a_code_that_is_not_a_utm_zone_is_refused(epsg):
    with pytest.raises(ValueError, match='utm_epsg'):
        UtmProjector(epsg)


def test_covariance_gives_the_worse_horizontal_sigma_or_inf_when_unknown():
    assert horizontal_std([4.0, 0, 0, 0, 9.0, 0, 0, 0, 1.0], 2) == pytest.approx(3.0)
    assert math.isinf(horizontal_std([4.0, 0, 0, 0, 9.0, 0, 0, 0, 1.0], 0))
    assert math.isinf(horizontal_std([math.nan, 0, 0, 0, 1.0, 0, 0, 0, 1.0], 1))


def test_the_gate_grades_status_covariance_and_speed():
    gate = FixGate(max_horizontal_std_m=3.0, max_speed_mps=2.0, jump_sigma=3.0)
    assert gate.grade(GpsFix(0.0, 0, 0, -1, 1.0), 0.0, 0.0) == NO_FIX
    assert gate.grade(GpsFix(0.0, 0, 0, 0, math.inf), 0.0, 0.0) == UNKNOWN_COVARIANCE
    assert gate.grade(GpsFix(0.0, 0, 0, 0, 5.0), 0.0, 0.0) == POOR_COVARIANCE
    for stamp, easting, grade in [(0.0, 0.0, GOOD), (1.0, 3.4, GOOD),  # 2 m/s + 3 sigma = 3.5 m
                                  (2.0, 7.0, JUMP),  # 3.6 m in 1 s from the last accepted fix
                                  (3.0, 7.0, GOOD)]:  # 3.6 m in 2 s
        fix = GpsFix(stamp, 0, 0, 0, 0.5)
        assert gate.grade(fix, easting, 0.0) == grade
        if grade == GOOD:
            gate.accept(fix, easting, 0.0)
    assert gate.grade(GpsFix(3.5, 0, 0, 0, 0.5), 500.0, 0.0) == JUMP
    gate.reset()
    assert gate.grade(GpsFix(3.5, 0, 0, 0, 0.5), 500.0, 0.0) == GOOD


def test_denied_zones_parse_and_refuse_bad_text():
    zones = parse_denied_zones('446000,4656000,25; 446100.5,4656200,10;')
    assert [z.radius_m for z in zones] == [25.0, 10.0]
    assert zones[0].contains(446_010.0, 4_656_010.0) and not zones[1].contains(446_000.0, 4_656_000.0)
    assert parse_denied_zones('') == []
    with pytest.raises(ValueError, match='EASTING,NORTHING,RADIUS'):
        parse_denied_zones('446000,4656000')
    with pytest.raises(ValueError, match='positive radius'):
        parse_denied_zones('446000,4656000,0')


def test_a_site_bundle_denies_gps_around_its_exits_with_a_gps_point(tmp_path):
    (tmp_path / 'site.yaml').write_text(
        'name: demo\nexits:\n'
        '  - {id: lab_stairs, type: stairs, map: lab_l1, position: [1, 2]}\n'
        '  - {id: lab_entrance, type: outdoors, map: lab_l1, position: [30, 1.5], gps: [42.0565, -87.6753]}\n')
    projector = UtmProjector(32616)
    zones = denied_zones_from_site(tmp_path, projector, 20.0)
    assert len(zones) == 1 and zones[0].radius_m == 20.0
    assert zones[0].contains(*projector.to_utm(42.0566, -87.6753))  # 11 m north of the entrance
    (tmp_path / 'site.yaml').write_text('exits:\n  - {id: e, gps: [42.0]}\n')
    with pytest.raises(ValueError, match=r'exits\[0\]\.gps'):
        denied_zones_from_site(tmp_path / 'site.yaml', projector, 20.0)
    with pytest.raises(ValueError, match='cannot read'):
        denied_zones_from_site(tmp_path / 'missing.yaml', projector, 20.0)
