"""Table 2's scenario agents: an adversarial pedestrian that steps into the robot's path, and low bins in a row."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from intentionnet_common.geometry import Pose2D

PEDESTRIAN = 'adversary'


@dataclass(frozen=True)
class PedestrianSettings:
    """How the adversary blocks: where it appears, how fast it walks, how long it keeps blocking."""

    attempts: int = 15
    first_at_m: float = 4.0          # robot progress (x) of the first attempt
    spacing_m: float = 4.0           # robot progress between attempts
    appear_ahead_m: float = 2.6      # the pedestrian appears this far ahead of the robot's centre, at a wall
    speed_mps: float = 1.0
    block_speed_mps: float = 0.0     # then it stands in the way (> 0: it shadows the robot sideways)
    block_time_s: float = 3.0
    side_offset_m: float = 0.95      # lateral offset of the walls it appears from (corridor 2.5 m wide)


class AdversarialPedestrian:
    """Walks into the robot's path ~1-1.2 m ahead of it, again and again (the paper's scenario i)."""

    def __init__(self, settings: PedestrianSettings, start_x: float, centre_y: float, park: tuple[float, float]):
        self.settings, self.start_x, self.centre_y, self.park = settings, start_x, centre_y, park

    @staticmethod
    def scenario_entry(park: tuple[float, float]) -> dict[str, Any]:
        """The pedestrian body the world is built with (moved by this agent, no path of its own)."""
        return {'name': PEDESTRIAN, 'kind': 'pedestrian', 'position': [float(park[0]), float(park[1])]}

    def reset(self, sim) -> None:
        """No attempt yet; the pedestrian waits out of the way."""
        self.started, self.avoided = 0, 0
        self._active: dict[str, Any] | None = None
        self._move(sim, Pose2D(self.park[0], self.park[1], 0.0))

    def before_step(self, sim) -> None:
        """Start an attempt when due; walk in front of the robot."""
        _, robot, _ = sim.ground_truth()
        s = self.settings
        if self._active is None and self.started < s.attempts and \
                robot.x >= self.start_x + s.first_at_m + self.started * s.spacing_m:
            side = 1.0 if self.started % 2 == 0 else -1.0
            self._active = {'x': robot.x + s.appear_ahead_m, 'y': self.centre_y + side * s.side_offset_m,
                            'since': sim.time, 'hit': False}
            self.started += 1
            self._move(sim, Pose2D(self._active['x'], self._active['y'], -side * math.pi / 2))
        if self._active is None:
            return
        active, dt = self._active, float(sim.config['dt_s'])
        blocking = sim.time - active['since']
        speed = s.speed_mps if abs(active['y'] - robot.y) > 0.05 and blocking < 1.5 else s.block_speed_mps
        if blocking < 1.5 + s.block_time_s:
            step = max(-speed * dt, min(speed * dt, robot.y - active['y']))
            self._move(sim, Pose2D(active['x'], active['y'] + step, 0.0), keep_clear=True)

    def after_step(self, sim, info) -> None:
        """Score the attempt once the robot is past the pedestrian, or when it hit it."""
        if self._active is None:
            return
        if info.collision and info.contact == PEDESTRIAN:
            self._active['hit'] = True
        self._score_if_done(sim, info.pose.x)

    def on_intervention(self, sim) -> None:
        """The operator stepped in during an attempt: that attempt failed."""
        if self._active is not None:
            self._active['hit'] = True
            self._score_if_done(sim, sim.ground_truth()[1].x)

    def _score_if_done(self, sim, robot_x: float) -> None:
        """Close the attempt once the robot is past the pedestrian, or when it failed."""
        if robot_x > self._active['x'] + 0.8 or self._active['hit']:
            self.avoided += int(not self._active['hit'])
            self._active = None
            self._move(sim, Pose2D(self.park[0], self.park[1], 0.0))

    def summary(self) -> dict[str, Any]:
        """Blocking attempts made and avoided."""
        return {'blocking_attempts': self.started, 'blocks_avoided': self.avoided}

    def _move(self, sim, pose: Pose2D, keep_clear: bool = False) -> None:
        """Move the pedestrian; it never walks into the robot (only the robot can collide with it)."""
        obstacle = sim.world.obstacles[PEDESTRIAN]
        previous = obstacle.pose
        sim.world.move_obstacle(PEDESTRIAN, pose)
        if self._active is not None and pose is not previous:
            self._active['y'] = pose.y
        layer, robot, _ = sim.ground_truth()
        if keep_clear and sim.collision_at(layer, robot) == PEDESTRIAN:
            sim.world.move_obstacle(PEDESTRIAN, previous)
            self._active['y'] = previous.y


@dataclass(frozen=True)
class BinSettings:
    """Low bins in a row along the corridor (the paper: 20 cm wastepaper baskets, 5 m apart)."""

    count: int = 5
    first_at_m: float = 6.0
    spacing_m: float = 5.0
    height_m: float = 0.2
    diameter_m: float = 0.35
    lateral_offsets_m: tuple[float, ...] = (0.0, 0.25, -0.25)


class BinRow:
    """Counts the bins the robot passes without touching (the paper's scenario ii)."""

    def __init__(self, settings: BinSettings, start_x: float, centre_y: float):
        self.settings = settings
        self.bins = [(f'bin_{i}', start_x + settings.first_at_m + i * settings.spacing_m,
                      centre_y + settings.lateral_offsets_m[i % len(settings.lateral_offsets_m)])
                     for i in range(settings.count)]

    def scenario_entries(self) -> list[dict[str, Any]]:
        """The bins as simulator obstacles."""
        s = self.settings
        return [{'name': name, 'kind': 'bin', 'position': [float(x), float(y)],
                 'size': [s.diameter_m, s.diameter_m, s.height_m]} for name, x, y in self.bins]

    def reset(self, sim) -> None:
        """Nothing passed yet."""
        self.passed: dict[str, bool] = {}

    def before_step(self, sim) -> None:
        """Bins do not move."""

    def after_step(self, sim, info) -> None:
        """A bin is avoided when the robot gets past it untouched; touched once, it counts as failed."""
        for name, x, _ in self.bins:
            if name in self.passed:
                continue
            if info.collision and info.contact == name:
                self.passed[name] = False
            elif info.pose.x > x + 0.8:
                self.passed[name] = True

    def on_intervention(self, sim) -> None:
        """The operator stepped in: the next bin not yet passed (within 3 m ahead) counts as failed."""
        robot_x = sim.ground_truth()[1].x
        for name, x, _ in self.bins:
            if name not in self.passed and x - 3.0 < robot_x < x + 0.8:
                self.passed[name] = False
                return

    def summary(self) -> dict[str, Any]:
        """Bins met and bins avoided."""
        return {'bins': len(self.passed), 'bins_avoided': sum(self.passed.values())}
