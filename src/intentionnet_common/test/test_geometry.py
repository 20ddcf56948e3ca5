import math

import pytest

from intentionnet_common.geometry import Pose2D, quaternion_from_yaw, wrap_angle, yaw_from_quaternion


def test_compose_then_between_recovers_the_increment():
    start = Pose2D(1.0, 2.0, 0.7)
    delta = Pose2D(0.5, -0.2, 0.3)
    end = start.compose(delta)
    recovered = start.between(end)
    assert recovered.x == pytest.approx(delta.x)
    assert recovered.y == pytest.approx(delta.y)
    assert recovered.yaw == pytest.approx(delta.yaw)


def test_compose_moves_along_the_heading():
    end = Pose2D(0.0, 0.0, math.pi / 2).compose(Pose2D(1.0, 0.0, 0.0))
    assert (end.x, end.y) == pytest.approx((0.0, 1.0))


@pytest.mark.parametrize('yaw', [-3.0, -1.0, 0.0, 0.5, 3.1])
def test_quaternion_round_trip(yaw):
    assert yaw_from_quaternion(*quaternion_from_yaw(yaw)) == pytest.approx(yaw)


def test_wrap_angle_range():
    assert wrap_angle(3 * math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(-0.25) == pytest.approx(-0.25)
