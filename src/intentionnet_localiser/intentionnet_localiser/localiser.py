"""GPS / odometry localisation on the map-lite layers (paper section 5.3), free of ROS.

The pose in the current layer is `odom_to_layer ⊕ odometry`: odometry increments composed in
SE(2) onto the last anchor. Re-anchoring (initial pose, an Exit crossed) resets that transform.
Outdoors in layer `utm`, fixes that pass the gates (receiver status, covariance, a speed-gated
jump test between fixes, an innovation gate against the pose) switch to GPS mode with hysteresis
and correct the translation with a gain that weighs the drift accumulated since the last
correction against the fix's own uncertainty, capped per fix (so the pose never jumps further
than the evidence supports); straight stretches of GPS track correct its rotation (the heading
offset between odometry yaw and UTM).
"""

from __future__ import annotations

import json
import math
from collections import deque
from dataclasses import dataclass, field

from intentionnet_common.geometry import Pose2D, wrap_angle
from intentionnet_localiser.gps import (
    GOOD,
    INCONSISTENT,
    NO_FIX,
    STATUS_FIX,
    DeniedZone,
    FixGate,
    GpsFix,
    UtmProjector,
    denied_zones_from_site,
    parse_denied_zones,
)
from intentionnet_localiser.heading import HeadingOffsetEstimator

UTM_LAYER = 'utm'
GPS_MODE = 'gps'
ODOMETRY_MODE = 'odometry'


@dataclass(frozen=True)
class LocaliserConfig:
    """Tuning of the localiser; the node fills it from its ROS parameters."""

    utm_epsg: int = 32616
    max_horizontal_std_m: float = 3.0
    max_speed_mps: float = 2.5
    jump_sigma: float = 3.0
    gps_enter_count: int = 5
    gps_exit_count: int = 3
    gps_timeout_s: float = 3.0
    odom_drift_fraction: float = 0.05
    heading_baseline_m: float = 8.0
    heading_min_straightness: float = 0.95
    heading_std_rad: float = 0.2
    yaw_drift_rad_per_m: float = 0.0005
    max_correction_m: float = 3.0
    innovation_slack_m: float = 2.0
    gps_reconcile_count: int = 10
    odometry_reset_slack_m: float = 0.5
    anchor_history_s: float = 5.0     # how far back a stamped anchor (initialpose) may refer
    denied_zones: tuple[DeniedZone, ...] = ()


def config_from_parameters(values: dict) -> LocaliserConfig:
    """The configuration from the node's parameter values (denied zones from the text and the site bundle)."""
    zones = parse_denied_zones(values['gps_denied_zones'])
    if values['site_bundle']:
        projector = UtmProjector(values['utm_epsg'])
        zones += denied_zones_from_site(values['site_bundle'], projector, values['building_radius_m'])
    fields = {name: values[name] for name in LocaliserConfig.__dataclass_fields__ if name in values}
    return LocaliserConfig(**fields, denied_zones=tuple(zones))


@dataclass(frozen=True)
class ExitCrossing:
    """The planner's `plan/exit_crossed` event: the Exit passed and where it lies in the new layer."""

    exit_id: str | None
    layer: str
    x: float
    y: float
    yaw: float | None
    from_layer: str | None = None    # the pose the planner saw when it called the crossing ...
    from_pose: Pose2D | None = None  # ... so the motion since then is carried into the new layer


def parse_exit_crossed(text: str) -> ExitCrossing:
    """Read `{"exit": id, "layer": new_layer, "x", "y", "yaw", "from": {"layer", "x", "y", "yaw"}}` (exit, yaw
    and from may be null or absent)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f'plan/exit_crossed: not JSON ({exc}): {text[:80]!r}') from exc
    if not isinstance(data, dict):
        raise ValueError(f'plan/exit_crossed: expected a JSON object, got {text[:80]!r}')
    missing = [key for key in ('exit', 'layer', 'x', 'y') if key not in data]
    if missing:
        raise ValueError(f'plan/exit_crossed: missing {", ".join(missing)} in {text[:80]!r}')
    if not isinstance(data['layer'], str) or not data['layer']:
        raise ValueError(f'plan/exit_crossed: "layer" must be a non-empty string, got {data["layer"]!r}')
    try:
        x, y = float(data['x']), float(data['y'])
        yaw = None if data.get('yaw') is None else float(data['yaw'])
    except (TypeError, ValueError) as exc:
        raise ValueError(f'plan/exit_crossed: x, y, yaw must be numbers in {text[:80]!r}') from exc
    if not all(math.isfinite(v) for v in (x, y, yaw if yaw is not None else 0.0)):
        raise ValueError(f'plan/exit_crossed: x, y, yaw must be finite in {text[:80]!r}')
    exit_id = None if data['exit'] is None else str(data['exit'])
    from_layer, from_pose = _parse_from(data.get('from'), text)
    return ExitCrossing(exit_id, data['layer'], x, y, yaw, from_layer, from_pose)


def _parse_from(data, text: str) -> tuple[str | None, Pose2D | None]:
    """The optional `"from": {"layer", "x", "y", "yaw"}` of a crossing message."""
    if data is None:
        return None, None
    if not isinstance(data, dict) or not isinstance(data.get('layer'), str) or not data['layer']:
        raise ValueError(f'plan/exit_crossed: "from" must be an object with a non-empty "layer" in {text[:80]!r}')
    try:
        pose = Pose2D(float(data['x']), float(data['y']), float(data['yaw']))
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f'plan/exit_crossed: "from" needs numbers x, y, yaw in {text[:80]!r}') from exc
    if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.yaw)):
        raise ValueError(f'plan/exit_crossed: "from" x, y, yaw must be finite in {text[:80]!r}')
    return data['layer'], pose


@dataclass
class Counters:
    """Messages dropped or rejected, for the status."""

    odom_nan: int = 0
    odom_out_of_order: int = 0
    odom_resets: int = 0
    gps_nan: int = 0
    gps_out_of_order: int = 0
    gps_accepted: int = 0
    gps_rejected: int = 0
    anchors: int = 0


@dataclass
class _PendingAnchor:
    layer: str
    pose: Pose2D
    std_m: float
    stamp: float | None = None   # the pose holds at this odometry time (None: now)


@dataclass
class Localiser:
    """The localiser's state machine: feed it odometry, fixes and anchors; read `pose`, `layer`, `mode`."""

    config: LocaliserConfig = field(default_factory=LocaliserConfig)

    def __post_init__(self) -> None:
        cfg = self.config
        self.projector = UtmProjector(cfg.utm_epsg)
        self.gate = FixGate(cfg.max_horizontal_std_m, cfg.max_speed_mps, cfg.jump_sigma)
        self.heading = HeadingOffsetEstimator(cfg.heading_baseline_m, cfg.heading_min_straightness)
        self.counters = Counters()
        self.layer: str | None = None
        self.mode = ODOMETRY_MODE
        self.position_std_m = math.inf
        self.heading_std_rad = math.inf
        self.distance_since_anchor_m = 0.0
        self.last_fix_quality = 'none'
        self.last_fix_std_m = math.inf
        self.anchor_exit: str | None = None
        self._odom_to_layer: Pose2D | None = None
        self._odom: Pose2D | None = None
        self._odom_stamp = -math.inf
        self._history: deque[tuple[float, Pose2D]] = deque()  # recent odometry, for stamped anchors
        self._fix_stamp = -math.inf
        self._last_good_fix_stamp = -math.inf
        self._good_streak = 0
        self._bad_streak = 0
        self._pending: _PendingAnchor | None = None
        self._disagreement: tuple[int, tuple[float, float, float]] | None = None  # (count, last inconsistent fix)

    # -- what the node publishes ------------------------------------------------------------
    @property
    def pose(self) -> Pose2D | None:
        """The pose in `layer`, or None before the first anchor and odometry."""
        if self._odom_to_layer is None or self._odom is None:
            return None
        return self._odom_to_layer.compose(self._odom)

    @property
    def heading_offset(self) -> float | None:
        """Rotation from the odometry frame to the current layer's frame."""
        return None if self._odom_to_layer is None else self._odom_to_layer.yaw

    # -- inputs -----------------------------------------------------------------------------
    def anchor(self, layer: str, pose: Pose2D, std_m: float, exit_id: str | None = None,
               stamp: float | None = None) -> None:
        """Place the robot at `pose` in `layer` (initial pose or an Exit), as of odometry time `stamp` (None: now).

        The motion since `stamp` is composed on; an anchor from the future, or before any odometry, waits for it."""
        if not layer:
            raise ValueError('anchor: the layer must be a non-empty string')
        self._pending = _PendingAnchor(layer, pose, std_m, stamp)
        self.anchor_exit = exit_id
        self._apply_pending_if_due()

    def cross_exit(self, crossing: ExitCrossing) -> None:
        """Re-anchor at the Exit in the new layer; without a yaw keep the current heading.

        With the planner's `from` pose, the motion since it called the crossing is composed on: the message
        arrives a few odometry steps late, and a robot turning meanwhile would otherwise get a stale heading."""
        current = self.pose
        late = current is not None and crossing.from_pose is not None and crossing.from_layer == self.layer
        seen = crossing.from_pose if late else current
        yaw = crossing.yaw if crossing.yaw is not None else (seen.yaw if seen else 0.0)
        target = Pose2D(crossing.x, crossing.y, yaw)
        if late:
            target = target.compose(crossing.from_pose.between(current))
        std = self.position_std_m if math.isfinite(self.position_std_m) else 1.0
        self.anchor(crossing.layer, target, std, crossing.exit_id)

    def update_odometry(self, stamp: float, odom: Pose2D) -> bool:
        """One odometry pose (in its own `odom` frame); returns False when it was dropped."""
        if not all(math.isfinite(v) for v in (stamp, odom.x, odom.y, odom.yaw)):
            self.counters.odom_nan += 1
            return False
        if stamp <= self._odom_stamp:
            self.counters.odom_out_of_order += 1
            return False
        previous, previous_stamp = self._odom, self._odom_stamp
        self._odom, self._odom_stamp = odom, stamp
        self._remember_odometry(stamp, odom)
        if previous is not None:
            self._integrate(previous, stamp - previous_stamp)
        self._apply_pending_if_due()
        return True

    def _integrate(self, previous: Pose2D, dt: float) -> None:
        """Grow the uncertainty with the distance walked, or absorb an odometry reset."""
        step = math.hypot(self._odom.x - previous.x, self._odom.y - previous.y)
        if self._odom_to_layer is not None and step > self._max_step(dt):
            self._absorb_odometry_reset(previous)
            return
        self.distance_since_anchor_m += step
        self.position_std_m += self.config.odom_drift_fraction * step
        self.heading_std_rad += self.config.yaw_drift_rad_per_m * step
        self._check_gps_timeout(self._odom_stamp)

    def update_gps(self, fix: GpsFix) -> str | None:
        """One fix; returns its quality, or None when it was dropped (NaN, out of order)."""
        if not math.isfinite(fix.stamp) or (fix.status >= STATUS_FIX and not fix.is_finite()):
            self.counters.gps_nan += 1
            return None
        if fix.stamp <= self._fix_stamp:
            self.counters.gps_out_of_order += 1
            return None
        self._fix_stamp = fix.stamp
        self.last_fix_std_m = fix.horizontal_std_m
        if fix.status < STATUS_FIX:  # receivers send NaN coordinates with it
            easting = northing = math.nan
            quality = NO_FIX
        else:
            easting, northing = self.projector.to_utm(fix.latitude, fix.longitude)
            quality = self._check_against_pose(fix, easting, northing, self.gate.grade(fix, easting, northing))
            if quality == GOOD:
                self.gate.accept(fix, easting, northing)
        self.last_fix_quality = quality
        denied = self.layer != UTM_LAYER or self._in_denied_zone(easting, northing)
        usable = quality == GOOD and not denied
        self._count_streaks(usable, denied)
        if not usable:
            self.counters.gps_rejected += 1
            self.heading.reset()
            return quality
        self._last_good_fix_stamp = fix.stamp
        if self.mode == GPS_MODE and self._odom is not None:
            self.counters.gps_accepted += 1
            self._correct_position(easting, northing, fix.horizontal_std_m)
            self._correct_heading(easting, northing, fix.horizontal_std_m)
        return quality

    # -- internals --------------------------------------------------------------------------
    def _check_gps_timeout(self, now: float) -> None:
        """Leave GPS mode when no usable fix came for `gps_timeout_s` (an outage sends no bad fixes)."""
        if self.mode == GPS_MODE and now - self._last_good_fix_stamp > self.config.gps_timeout_s:
            self._set_mode(ODOMETRY_MODE)

    def _max_step(self, dt: float) -> float:
        """The furthest one odometry step can plausibly move; more is an odometry reset."""
        return self.config.max_speed_mps * dt + self.config.odometry_reset_slack_m

    def _absorb_odometry_reset(self, previous: Pose2D) -> None:
        """The odometry source restarted (VIO reset): keep the pose where it was."""
        self.counters.odom_resets += 1
        pose = self._odom_to_layer.compose(previous)
        self._odom_to_layer = pose.compose(self._odom.inverse())
        self.heading.reset()
        self._history.clear()  # older odometry lives in the frame the source left
        self._remember_odometry(self._odom_stamp, self._odom)

    def _remember_odometry(self, stamp: float, odom: Pose2D) -> None:
        """Keep `anchor_history_s` of odometry so a stamped anchor finds the odometry of its time."""
        self._history.append((stamp, odom))
        while self._history[0][0] < stamp - self.config.anchor_history_s:
            self._history.popleft()

    def _odometry_at(self, stamp: float | None) -> Pose2D:
        """The odometry at `stamp` (the latest at or before it; the oldest kept when it is older still)."""
        if stamp is None or stamp < self._history[0][0] - self.config.anchor_history_s:
            return self._odom  # no stamp, or one from another clock
        earlier = [odom for t, odom in self._history if t <= stamp]
        return earlier[-1] if earlier else self._history[0][1]

    def _apply_pending_if_due(self) -> None:
        """Apply the waiting anchor once odometry of its time has come."""
        pending = self._pending
        if pending is None or self._odom is None:
            return
        horizon = self._odom_stamp + self.config.anchor_history_s  # beyond it: another clock, take it as now
        if pending.stamp is None or pending.stamp <= self._odom_stamp or pending.stamp > horizon:
            self._apply_pending()

    def _apply_pending(self) -> None:
        """Make the waiting anchor the pose now: a fresh transform, sigmas, distance and GPS state."""
        pending, self._pending = self._pending, None
        if pending is None:
            return
        self._odom_to_layer = pending.pose.compose(self._odometry_at(pending.stamp).inverse())
        self.layer = pending.layer
        self.position_std_m = pending.std_m
        self.heading_std_rad = self.config.heading_std_rad
        self.distance_since_anchor_m = 0.0
        self.counters.anchors += 1
        self.gate.reset()
        self.heading.reset()
        self._good_streak = self._bad_streak = 0
        self._set_mode(ODOMETRY_MODE)

    def _count_streaks(self, usable: bool, denied: bool) -> None:
        """Hysteresis: N usable fixes in a row to enter GPS mode, M unusable ones (or one denied) to leave it."""
        if usable:
            self._good_streak, self._bad_streak = self._good_streak + 1, 0
            if self.mode == ODOMETRY_MODE and self._good_streak >= self.config.gps_enter_count:
                self._set_mode(GPS_MODE)
        else:
            self._good_streak, self._bad_streak = 0, self._bad_streak + 1
            if self.mode == GPS_MODE and (self._bad_streak >= self.config.gps_exit_count or denied):
                self._set_mode(ODOMETRY_MODE)

    def _set_mode(self, mode: str) -> None:
        """Switch modes; a heading stretch never spans a switch."""
        if mode != self.mode:
            self.mode = mode
            self.heading.reset()

    def _in_denied_zone(self, easting: float, northing: float) -> bool:
        """Beside a building, judged by the fix and by the pose (a multipath fix may lie outside)."""
        pose = self.pose
        points = [(easting, northing)] + ([(pose.x, pose.y)] if pose is not None and self.layer == UTM_LAYER else [])
        return any(zone.contains(*point) for zone in self.config.denied_zones for point in points)

    def _check_against_pose(self, fix: GpsFix, easting: float, northing: float, quality: str) -> str:
        """Innovation gate: a fix far outside what the pose's and the fix's sigmas allow is INCONSISTENT.

        That refuses sustained multipath while the odometry holds the pose. When `gps_reconcile_count`
        inconsistent fixes in a row agree with each other, the pose is what is wrong: the fix is GOOD,
        and the position sigma grows to the disagreement so the blend moves the pose over.
        """
        pose = self.pose
        if quality != GOOD or pose is None or self.layer != UTM_LAYER or math.isinf(self.position_std_m):
            self._disagreement = None
            return quality
        innovation = math.hypot(easting - pose.x, northing - pose.y)
        allowed = self.config.jump_sigma * math.hypot(self.position_std_m, fix.horizontal_std_m)
        if innovation <= allowed + self.config.innovation_slack_m:
            self._disagreement = None
            return GOOD
        chain = self._disagreement
        count = chain[0] + 1 if chain and self.gate.consistent(chain[1], fix, easting, northing) else 1
        self._disagreement = (count, (fix.stamp, easting, northing))
        if count < self.config.gps_reconcile_count:
            return INCONSISTENT
        self._disagreement = None
        self.position_std_m = max(self.position_std_m, innovation)
        self._good_streak = max(self._good_streak, count - 1)  # the agreeing chain is the entry evidence
        return GOOD

    def _correct_position(self, easting: float, northing: float, fix_std: float) -> None:
        """Blend towards the fix: a scalar Kalman gain (drift since the last fix vs the fix's sigma), each step capped.

        The part of the correction held back by the cap stays in the position sigma, so the gain
        stays high until the pose has caught up with consistent fixes.
        """
        pose = self.pose
        predicted_var = self.position_std_m ** 2
        if math.isinf(predicted_var):  # never placed: the first usable fix is all the evidence there is
            gain, cap = 1.0, math.inf
        else:
            gain, cap = predicted_var / (predicted_var + fix_std ** 2), self.config.max_correction_m
        dx, dy = gain * (easting - pose.x), gain * (northing - pose.y)
        wanted = math.hypot(dx, dy)
        scale = min(1.0, cap / wanted) if wanted > 0.0 else 1.0
        t = self._odom_to_layer
        self._odom_to_layer = Pose2D(t.x + scale * dx, t.y + scale * dy, t.yaw)
        updated_var = fix_std ** 2 if math.isinf(predicted_var) else (1.0 - gain) * predicted_var
        self.position_std_m = math.sqrt(updated_var) + (1.0 - scale) * wanted

    def _correct_heading(self, easting: float, northing: float, fix_std: float) -> None:
        """Rotate the odometry-to-UTM transform towards a measured offset by a Kalman gain, keeping the position."""
        measured = self.heading.add(self._odom, easting, northing, fix_std)
        if measured is None:
            return
        sample, sample_std = measured
        t = self._odom_to_layer
        variance = self.heading_std_rad ** 2
        gain = 1.0 if math.isinf(variance) else variance / (variance + sample_std ** 2)
        yaw = wrap_angle(t.yaw + gain * wrap_angle(sample - t.yaw))
        self.heading_std_rad = sample_std if math.isinf(variance) else math.sqrt((1.0 - gain) * variance)
        pose = self.pose
        rotated = Pose2D(0.0, 0.0, yaw).compose(Pose2D(self._odom.x, self._odom.y, 0.0))
        self._odom_to_layer = Pose2D(pose.x - rotated.x, pose.y - rotated.y, yaw)
