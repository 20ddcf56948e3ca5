"""The simulated teleoperator: pure pursuit on the route with speed regulation, wall avoidance, giving way to people
and smooth commands.

The expert sees ground truth. `DartNoise` perturbs what is executed (DART: Laskey et al. 2017)
while the expert's clean command stays the recorded label, so the data shows recoveries.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields

import numpy as np

from intentionnet_common.geometry import Pose2D, wrap_angle

AHEAD_POINTS = np.array([[0.6, 0.0], [1.0, 0.0], [1.4, 0.0]])   # body-frame points the expert checks ahead


@dataclass(frozen=True)
class ExpertConfig:
    """Driving style of the expert (metres, seconds, radians); defaults suit a Spot indoors."""

    cruise_mps: float = 0.9
    min_mps: float = 0.15
    max_angular_radps: float = 0.9
    lookahead_min_m: float = 0.9
    lookahead_max_m: float = 1.6
    lookahead_gain_s: float = 0.6
    preview_m: float = 3.0                # route curvature this far ahead slows the expert down
    turn_slowdown: float = 0.65           # share of cruise speed given up for a 90-degree turn ahead
    turn_in_place_rad: float = 1.0        # heading error beyond which the expert turns on the spot
    slow_clearance_m: float = 0.8         # closer to a wall than this: slow down
    stop_clearance_m: float = 0.35
    people_slow_m: float = 1.2            # someone this close to the path just ahead: slow down ...
    people_stop_m: float = 0.15           # ... and this close (in the way, not in their lane beside it): stop
    avoid_gain: float = 1.2               # rad/s per metre of left-right clearance difference
    avoid_within_m: float = 0.75
    accel_mps2: float = 0.8
    decel_mps2: float = 1.2
    angular_accel_radps2: float = 2.0
    smoothing: float = 0.35               # first-order lag on commands (0: none), per step at 10 Hz
    goal_tolerance_m: float = 0.6
    body_margin_m: float = 0.08           # the whole body, swept over the look-ahead, keeps this far from walls
    sweep_horizon_s: float = 0.8          # how far ahead a command's swept body is checked

    @classmethod
    def from_dict(cls, values: dict) -> ExpertConfig:
        """Build from a config mapping whose keys were checked against the defaults."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: float(v) for k, v in values.items() if k in known})


class ExpertDriver:
    """Follows a route polyline by pure pursuit; `command(...)` gives the clean (label) command."""

    def __init__(self, route_xy: np.ndarray, clearance_at, config: ExpertConfig | None = None, people_at=None,
                 body_m: tuple[float, float] = (1.1, 0.5)):
        """`clearance_at(points)`: distance to the nearest wall or furniture; `people_at(points)`: to the nearest person
        (they move, so they are not in the map); `body_m`: the robot's (length, width)."""
        self.config = config or ExpertConfig()
        self._clearance_at = clearance_at
        self._people_at = people_at or (lambda points: np.full(len(points), np.inf))
        self._outline = body_outline(*body_m)
        self._turn_radius_m = float(np.hypot(*np.abs(self._outline).max(axis=0)))   # swept turning on the spot
        self._command = (0.0, 0.0)
        self._spin_side = 0.0    # +1 / -1 while turning on the spot: the side is held until it faces the route
        self.follow(route_xy)

    def follow(self, route_xy: np.ndarray) -> None:
        """Follow a new route from its start (a replan) without stopping: the current command carries on."""
        self.route = np.asarray(route_xy, float)
        steps = np.linalg.norm(np.diff(self.route, axis=0), axis=1)
        self._s = np.concatenate([[0.0], np.cumsum(steps)])
        self._headings = np.arctan2(*np.diff(self.route, axis=0).T[::-1])
        self.progress_index = 0

    @property
    def length_m(self) -> float:
        """Route length."""
        return float(self._s[-1])

    @property
    def progress_m(self) -> float:
        """Arc length reached along the route."""
        return float(self._s[self.progress_index])

    def reset(self, progress_m: float = 0.0) -> None:
        """Start again (after a teleport) from a point on the route, standing still."""
        self.progress_index = int(np.searchsorted(self._s, progress_m))
        self.progress_index = min(self.progress_index, len(self.route) - 1)
        self._command = (0.0, 0.0)
        self._spin_side = 0.0

    def room_to_turn(self, pose: Pose2D) -> bool:
        """Whether the body can turn on the spot here and keep its margin from walls and from people nearby now."""
        centre = np.array([[pose.x, pose.y]])
        reach = self._turn_radius_m + self.config.body_margin_m
        walls, people = float(self._clearance_at(centre)[0]), float(self._people_at(centre)[0])
        return walls >= reach and people >= reach + self.config.people_slow_m   # people walk on into the turn

    def done(self, pose: Pose2D) -> bool:
        """Whether the goal is reached."""
        return bool(np.hypot(pose.x - self.route[-1, 0], pose.y - self.route[-1, 1]) < self.config.goal_tolerance_m)

    def command(self, pose: Pose2D, dt: float, turn_side: float = 0.0,
                believed: Pose2D | None = None) -> tuple[float, float]:
        """The clean command for this pose: what a careful operator would do now. `turn_side` (+1 left, -1 right) is
        the planner's word when it tells the robot to turn round: an operator turns the way the button says.
        `believed` (default: the true pose) is where the route is followed from, as an operator steering by an LPE
        drawn at that estimate; walls are avoided at the true pose either way."""
        self._advance(believed or pose)
        wanted_v, wanted_w = self._clear_of_walls(pose, *self._pursuit(pose, turn_side, believed))
        return self._smooth(wanted_v, wanted_w, dt)

    def _advance(self, pose: Pose2D, window_m: float = 4.0) -> None:
        """Move the progress index to the nearest route point within a window ahead (never backwards)."""
        start = self.progress_index
        stop = int(np.searchsorted(self._s, self._s[start] + window_m)) + 1
        candidates = self.route[start:stop]
        nearest = int(np.argmin(np.hypot(candidates[:, 0] - pose.x, candidates[:, 1] - pose.y)))
        self.progress_index = start + nearest

    def route_pose(self, s: float) -> Pose2D:
        """The route point at arc length s, facing along the route."""
        point = self._point_at(s)
        index = int(np.clip(np.searchsorted(self._s, s, side='right') - 1, 0, len(self._headings) - 1))
        return Pose2D(float(point[0]), float(point[1]), float(self._headings[index]))

    def _point_at(self, s: float) -> np.ndarray:
        """Route point at arc length s (clamped to the ends)."""
        s = float(np.clip(s, 0.0, self._s[-1]))
        return np.array([np.interp(s, self._s, self.route[:, 0]), np.interp(s, self._s, self.route[:, 1])])

    def _pursuit(self, pose: Pose2D, turn_side: float = 0.0, believed: Pose2D | None = None) -> tuple[float, float]:
        """Pure pursuit steering (from `believed`, default the true pose) and a speed limited by turns ahead,
        clearance (at the true pose) and the goal; far off the route's direction, a turn on the spot at full rate
        (pure pursuit's sin(alpha) would barely turn a robot facing away)."""
        cfg = self.config
        followed = believed or pose
        speed = abs(self._command[0])
        lookahead = float(np.clip(cfg.lookahead_min_m + cfg.lookahead_gain_s * speed,
                                  cfg.lookahead_min_m, cfg.lookahead_max_m))
        target = self._point_at(self.progress_m + lookahead)
        alpha = wrap_angle(math.atan2(target[1] - followed.y, target[0] - followed.x) - followed.yaw)
        if self.done(followed):
            return 0.0, 0.0
        if abs(alpha) > cfg.turn_in_place_rad:
            self._spin_side = turn_side or self._spin_side or math.copysign(1.0, alpha)
            return 0.0, self._spin_side * cfg.max_angular_radps
        self._spin_side = 0.0
        distance_left = max(self.length_m - self.progress_m, 0.0)
        v = min(cfg.cruise_mps * self._turn_factor(), self._clearance_speed(pose),
                math.sqrt(2.0 * cfg.decel_mps2 * 0.5 * max(distance_left - 0.2, 0.0)))
        v = max(v * math.cos(alpha) ** 2, cfg.min_mps) if distance_left > 0.3 else 0.0
        v = min(v, self._people_speed(pose))
        w = max(v, 0.4) * 2.0 * math.sin(alpha) / lookahead + self._avoidance(pose)
        return v, float(np.clip(w, -cfg.max_angular_radps, cfg.max_angular_radps))

    def _turn_factor(self) -> float:
        """1 on a straight, down to 1 - turn_slowdown before a right-angle turn."""
        cfg = self.config
        i0 = min(self.progress_index, len(self._headings) - 1)
        i1 = min(int(np.searchsorted(self._s, self.progress_m + cfg.preview_m)), len(self._headings) - 1)
        window = self._headings[i0:i1 + 1]
        turn = float(np.abs(np.diff(np.unwrap(window))).sum()) if len(window) > 1 else 0.0
        return 1.0 - cfg.turn_slowdown * min(turn / (math.pi / 2), 1.0)

    def _body_points(self, pose: Pose2D, offsets: np.ndarray) -> np.ndarray:
        """World coordinates of body-frame points."""
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return np.stack([pose.x + c * offsets[:, 0] - s * offsets[:, 1],
                         pose.y + s * offsets[:, 0] + c * offsets[:, 1]], axis=1)

    def _clearance_speed(self, pose: Pose2D) -> float:
        """Slow down near walls and obstacles ahead."""
        cfg = self.config
        ahead = self._clearance_at(self._body_points(pose, AHEAD_POINTS))
        closest = float(ahead.min())
        share = (closest - cfg.stop_clearance_m) / max(cfg.slow_clearance_m - cfg.stop_clearance_m, 1e-6)
        return cfg.cruise_mps * float(np.clip(share, 0.3, 1.0))

    def _people_speed(self, pose: Pose2D) -> float:
        """Give way: slower as someone comes close to the path just ahead, standing still when they are at it."""
        cfg = self.config
        person = float(self._people_at(self._body_points(pose, AHEAD_POINTS)).min())
        return cfg.cruise_mps * float(np.clip((person - cfg.people_stop_m) / cfg.people_slow_m, 0.0, 1.0))

    def _avoidance(self, pose: Pose2D) -> float:
        """Turn away from the nearer side (wall or person) when the body's front corners get close."""
        cfg = self.config
        corners = self._body_points(pose, np.array([[0.5, 0.3], [0.5, -0.3]]))
        left, right = np.minimum(self._clearance_at(corners), self._people_at(corners))
        if min(left, right) > cfg.avoid_within_m:
            return 0.0
        return cfg.avoid_gain * float(np.clip(left - right, -0.5, 0.5))

    def _clear_of_walls(self, pose: Pose2D, v: float, w: float) -> tuple[float, float]:
        """The wanted command if the whole body, swept along it, keeps the margin from walls; else the nearest command
        that does (slower, turning in place, or steering away), then one that clears a quarter of it, else the one
        that keeps the body farthest out. Already closer than the margin (after noise or a reset), it only asks for
        no closer. Never standing still: that only waits for an intervention.

        The corner and look-ahead checks see only the front: turning through a tight door swings the rest of a
        1.1 m body into the frame."""
        cfg = self.config
        if v == 0.0 and w == 0.0:
            return v, w   # standing still sweeps nothing
        need = min(cfg.body_margin_m, float(self._clearance_at(self._body_points(pose, self._outline)).min()))
        if self._swept_clearance(pose, v, w) >= need:
            return v, w
        turns = {w + 0.3, w - 0.3, w + 0.6, w - 0.6, 0.5 * w, 0.0}
        commands = {(v * scale, float(np.clip(turn, -cfg.max_angular_radps, cfg.max_angular_radps)))
                    for scale in (1.0, 0.5, 0.0) for turn in turns | {w}} - {(v, w), (0.0, 0.0)}
        candidates = sorted(commands, key=lambda c: abs(c[0] - v) / cfg.cruise_mps
                            + abs(c[1] - w) / cfg.max_angular_radps)
        swept = [(self._swept_clearance(pose, cv, cw), (cv, cw)) for cv, cw in candidates]
        for margin in (need, need / 4) if need > 0 else (need,):   # in a tight door, a closer shave beats standing
            for clearance, command in swept:
                if clearance >= margin:
                    return command
        return max(swept)[1]

    def _swept_clearance(self, pose: Pose2D, v: float, w: float, steps: int = 4) -> float:
        """The least wall clearance of the body outline at poses along the arc (v, w) over the look-ahead."""
        points = []
        for t in np.linspace(self.config.sweep_horizon_s / steps, self.config.sweep_horizon_s, steps):
            x, y, yaw = arc_pose(pose, v, w, float(t))
            points.append(self._body_points(Pose2D(x, y, yaw), self._outline))
        return float(self._clearance_at(np.concatenate(points)).min())

    def _smooth(self, v: float, w: float, dt: float) -> tuple[float, float]:
        """Acceleration limits and a short lag: a person's thumb on a joystick, not a step function."""
        cfg = self.config
        last_v, last_w = self._command
        blend = 1.0 - cfg.smoothing ** (dt / 0.1)
        v = last_v + blend * (v - last_v)
        w = last_w + blend * (w - last_w)
        dv_max = (cfg.accel_mps2 if v > last_v else cfg.decel_mps2) * dt
        v = last_v + float(np.clip(v - last_v, -dv_max, dv_max))
        w = last_w + float(np.clip(w - last_w, -cfg.angular_accel_radps2 * dt, cfg.angular_accel_radps2 * dt))
        self._command = (v, w)
        return v, w


def body_outline(length_m: float, width_m: float, spacing_m: float = 0.15) -> np.ndarray:
    """The edge points of the simulator's footprint lattice (body frame), no farther apart than spacing_m."""
    from intentionnet_bridge.sim.collision import footprint_points  # the simulator imports MuJoCo: only when driving

    points = footprint_points(length_m, width_m, spacing_m)
    edge = np.isclose(np.abs(points[:, 0]), length_m / 2) | np.isclose(np.abs(points[:, 1]), width_m / 2)
    return points[edge]


def arc_pose(pose: Pose2D, v: float, w: float, t: float) -> tuple[float, float, float]:
    """Where a unicycle at pose gets to after t seconds of (v, w): the simulator's exact SE(2) motion."""
    from intentionnet_bridge.sim.motion import integrate

    return integrate(pose.x, pose.y, pose.yaw, np.array([v, 0.0, w]), t)


@dataclass(frozen=True)
class DartConfig:
    """Noise on the executed command: an Ornstein-Uhlenbeck wander, rare strong swerves and rarer turns on the spot
    that leave the robot facing away from the route, so the data shows it being told to turn round, and doing so."""

    angular_sigma_radps: float = 0.25
    linear_sigma_mps: float = 0.08
    correlation_s: float = 0.8
    swerve_rate_per_s: float = 0.08
    swerve_radps: float = 0.6
    swerve_duration_s: float = 1.2
    spin_rate_per_s: float = 0.02         # 0: none
    spin_radps: float = 0.9
    spin_min_rad: float = 1.8             # each spin turns a uniform angle in [min, max]
    spin_max_rad: float = 3.4
    spin_gap_s: float = 8.0               # after a spin, at least this long to turn back before the next


class DartNoise:
    """Perturbs the executed command; the label stays the expert's clean command."""

    def __init__(self, config: DartConfig, rng: np.random.Generator, scale: float = 1.0):
        self.config = config
        self.rng = rng
        self.scale = scale
        self._state = np.zeros(2)
        self._swerve_left_s = 0.0
        self._swerve_radps = 0.0
        self._spin_left_s = -math.inf   # seconds of the spin left; negative: how long since the last one
        self._spin_radps = 0.0

    def __call__(self, linear: float, angular: float, dt: float,
                 may_spin: Callable[[], bool] = lambda: True) -> tuple[float, float]:
        """The perturbed command to execute; a spin starts only where `may_spin()` (room to turn on the spot), asked
        only when one could start."""
        if self.scale <= 0.0:
            return linear, angular
        cfg = self.config
        if self._spinning(dt, may_spin):
            return 0.0, self._spin_radps
        decay = math.exp(-dt / cfg.correlation_s)
        sigma = np.array([cfg.linear_sigma_mps, cfg.angular_sigma_radps]) * self.scale
        self._state = decay * self._state + math.sqrt(1.0 - decay ** 2) * sigma * self.rng.standard_normal(2)
        if self._swerve_left_s <= 0.0 and self.rng.random() < cfg.swerve_rate_per_s * dt * self.scale:
            self._swerve_left_s = cfg.swerve_duration_s
            self._swerve_radps = cfg.swerve_radps * self.rng.choice([-1.0, 1.0])
        swerve = self._swerve_radps if self._swerve_left_s > 0.0 else 0.0
        self._swerve_left_s -= dt
        return max(linear + self._state[0], 0.0), angular + self._state[1] + swerve

    def _spinning(self, dt: float, may_start: Callable[[], bool]) -> bool:
        """Whether a turn on the spot overrides the command this step (one starts at spin_rate_per_s)."""
        cfg = self.config
        if self._spin_left_s <= -cfg.spin_gap_s and cfg.spin_rate_per_s > 0.0 and may_start() \
                and self.rng.random() < cfg.spin_rate_per_s * dt * self.scale:
            self._spin_radps = cfg.spin_radps * self.rng.choice([-1.0, 1.0])
            self._spin_left_s = self.rng.uniform(cfg.spin_min_rad, cfg.spin_max_rad) / cfg.spin_radps
        self._spin_left_s -= dt
        return self._spin_left_s > -dt
