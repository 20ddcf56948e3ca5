"""The offset between odometry yaw and the GPS frame, measured from the track while walking straight."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from intentionnet_common.geometry import Pose2D, wrap_angle


@dataclass
class HeadingOffsetEstimator:
    """Compares the direction of a straight stretch in odometry with the same stretch seen by GPS.

    GPS gives no heading, but over a baseline of several metres walked straight its track
    direction is good to about atan(sigma / baseline); the difference to the odometry track
    direction over the same stretch is the rotation from the odometry frame to UTM.
    """

    baseline_m: float
    min_straightness: float
    _start: tuple[Pose2D, float, float] | None = None  # (odometry pose, easting, northing)
    _path_m: float = 0.0
    _last_odom: Pose2D | None = None
    samples: int = field(default=0)

    def add(self, odom: Pose2D, easting: float, northing: float, fix_std: float) -> tuple[float, float] | None:
        """Feed an accepted fix with the odometry pose at its time; return (offset, its sigma) when one is ready."""
        if self._start is None or self._last_odom is None:
            self._restart(odom, easting, northing)
            return None
        self._path_m += math.hypot(odom.x - self._last_odom.x, odom.y - self._last_odom.y)
        self._last_odom = odom
        start_odom, start_e, start_n = self._start
        chord = math.hypot(odom.x - start_odom.x, odom.y - start_odom.y)
        if chord < self.baseline_m:
            return None
        sample = None
        if chord >= self.min_straightness * self._path_m:
            odom_track = math.atan2(odom.y - start_odom.y, odom.x - start_odom.x)
            gps_track = math.atan2(northing - start_n, easting - start_e)
            # Two fixes of sigma s, a chord c apart: the track direction is good to about sqrt(2) s / c.
            sample = (wrap_angle(gps_track - odom_track), math.sqrt(2.0) * fix_std / chord)
            self.samples += 1
        self._restart(odom, easting, northing)
        return sample

    def reset(self) -> None:
        """Drop the stretch in progress (a jump in either source breaks it)."""
        self._start = None
        self._last_odom = None
        self._path_m = 0.0

    def _restart(self, odom: Pose2D, easting: float, northing: float) -> None:
        self._start = (odom, easting, northing)
        self._last_odom = odom
        self._path_m = 0.0
