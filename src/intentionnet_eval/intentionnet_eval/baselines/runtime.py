"""What the baseline node decides each period, without ROS: fresh inputs, the layer's path, stop, arrive."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.baselines.config import BaselineConfig, make_baseline


@dataclass(frozen=True)
class LayeredPath:
    """The planner's path as points with the layer (map id or `utm`) each one lies on."""

    layers: tuple[str, ...]
    xy: np.ndarray

    def on_layer(self, layer: str) -> np.ndarray | None:
        """The first run of consecutive points on `layer` (None when the path never visits it or is too short)."""
        matches = np.flatnonzero(np.asarray(self.layers) == layer)
        if not len(matches):
            return None
        start = int(matches[0])
        end = start
        while end + 1 < len(self.layers) and self.layers[end + 1] == layer:
            end += 1
        run = self.xy[start:end + 1]
        return run if len(run) >= 2 else None


def scan_arrays(angle_min: float, angle_increment: float, ranges, range_min: float,
                range_max: float) -> tuple[np.ndarray, np.ndarray]:
    """LaserScan fields as (angles, ranges); returns outside [range_min, range_max] become inf (no echo)."""
    values = np.asarray(ranges, dtype=float)
    angles = angle_min + angle_increment * np.arange(len(values))
    valid = np.isfinite(values) & (values >= range_min) & (values <= range_max)
    return angles, np.where(valid, values, np.inf)


class BaselineRunner:
    """Holds the latest inputs with their times and turns them into one command per period."""

    def __init__(self, config: BaselineConfig):
        self.config = config
        self.controller = make_baseline(config)
        self.uses_scan = config.method == 'dwa'
        self.path: LayeredPath | None = None
        self._followed: tuple[str, bytes] | None = None
        self.pose: tuple[float, str, Pose2D] | None = None
        self.scan: tuple[float, tuple[np.ndarray, np.ndarray]] | None = None
        self.intention: str | None = None
        self.state = 'waiting for a path'
        self._last_time: float | None = None

    def offer_path(self, path: LayeredPath) -> None:
        """A new plan: the controller restarts on it when the layer's part changed."""
        self.path = path
        self._followed = None

    def offer_pose(self, time_s: float, layer: str, pose: Pose2D) -> None:
        """The localiser's estimate in its layer's frame."""
        self.pose = (time_s, layer, pose)

    def offer_scan(self, time_s: float, scan: tuple[np.ndarray, np.ndarray]) -> None:
        """The latest 2D scan, body frame."""
        self.scan = (time_s, scan)

    def offer_intention(self, word: str) -> None:
        """The planner's DLM word; only `stop` matters to a path tracker."""
        self.intention = word.strip().lower()

    def command(self, now_s: float) -> tuple[float, float]:
        """The next (linear, angular); zero whenever something needed is missing, stale, or says stop."""
        dt = self.config.node.stale_timeout_s if self._last_time is None else now_s - self._last_time
        self._last_time = now_s
        reason = self._blocked(now_s)
        if reason:
            self.state = reason
            self.controller.reset()
            return 0.0, 0.0
        _, layer, pose = self.pose
        polyline = self.path.on_layer(layer)
        if polyline is None:
            self.state = f'the path has no part on layer {layer!r}'
            return 0.0, 0.0
        key = (layer, polyline.tobytes())
        if key != self._followed:
            self.controller.set_path(polyline)
            self._followed = key
        scan = self.scan[1] if self.uses_scan else None
        linear, angular = self.controller.step(pose, min(max(dt, 1e-3), 1.0), scan)
        self.state = 'arrived' if self.controller.arrived(pose) else 'driving'
        return linear, angular

    def _blocked(self, now_s: float) -> str:
        """Why the robot must stand still now, or '' when it may drive."""
        timeout = self.config.node.stale_timeout_s
        if self.intention == 'stop':
            return 'stop intention'
        if self.path is None:
            return 'waiting for a path'
        if self.pose is None or now_s - self.pose[0] > timeout:
            return 'stale pose'
        if self.uses_scan and (self.scan is None or now_s - self.scan[0] > timeout):
            return 'stale scan'
        return ''

    def progress(self) -> float:
        """Metres done along the part of the path being followed."""
        follower = self.controller.follower
        return follower.progress_m if follower is not None else 0.0
