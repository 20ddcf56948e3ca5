"""What the robot believes it is at in an episode: dead-reckoned odometry, or odometry re-anchored by scan matching."""

from __future__ import annotations

import math

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.suites.drivers import scan_of
from intentionnet_localiser.scan_matcher import ScanMatchConfig, WallDistanceField, match_scan, scan_points


class OdometryLocaliser:
    """The start pose composed with drifting odometry; re-anchored where an intervention puts the robot."""

    def __init__(self, sim, pose: Pose2D):
        self._sim = sim
        self.anchor(pose)

    def anchor(self, pose: Pose2D) -> None:
        """Tie the current odometry reading to a known true pose."""
        self._anchor_pose = pose
        self._anchor_odom = self._sim.odometry()[0]

    def estimate(self) -> Pose2D:
        """Where the robot believes it is."""
        return self._anchor_pose.compose(self._anchor_odom.between(self._sim.odometry()[0]))

    def update(self) -> None:
        """Dead reckoning has nothing to correct with."""


class ScanMatchedLocaliser(OdometryLocaliser):
    """Drifting odometry re-anchored wherever the scan, matched on the map's walls, says the robot is."""

    def __init__(self, sim, pose: Pose2D, field: WallDistanceField, config: ScanMatchConfig, period_s: float):
        self._field, self._config, self._period_s = field, config, period_s
        self._next_match = -math.inf
        super().__init__(sim, pose)

    def anchor(self, pose: Pose2D) -> None:
        """A known pose: the walk since the last match starts again."""
        super().anchor(pose)
        self._last_odom, self._travelled_m = self._anchor_odom, 0.0

    def update(self) -> None:
        """Match the scan when one is due; an accepted match becomes the new anchor."""
        odom = self._sim.odometry()[0]
        self._travelled_m += math.hypot(odom.x - self._last_odom.x, odom.y - self._last_odom.y)
        self._last_odom = odom
        if self._sim.time < self._next_match:
            return
        self._next_match = self._sim.time + self._period_s
        angles, ranges = scan_of(self._sim)
        match = match_scan(self._field, self.estimate(), scan_points(angles, ranges, self._config), self._config,
                           self._travelled_m)
        if match.accepted:
            self.anchor(match.pose)


def make_localiser(kind: str, sim, start: Pose2D, world, config: ScanMatchConfig,
                   period_s: float) -> OdometryLocaliser | None:
    """The localiser an episode's `localisation` names, anchored at START (None for truth: the true pose is fed)."""
    if kind == 'odometry':
        return OdometryLocaliser(sim, start)
    if kind == 'scan':
        return ScanMatchedLocaliser(sim, start, world.wall_field, config, period_s)
    if kind == 'truth':
        return None
    raise ValueError(f'episode localisation must be truth, odometry or scan, got {kind!r}')
