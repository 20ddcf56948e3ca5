"""The paper's navigation metrics computed from a run's samples (section 6)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class RunMetrics:
    """One run, in the units of the paper's tables."""

    success: bool
    interventions: int
    execution_time_s: float
    path_length_m: float
    mean_jerk: float
    interventions_per_100m: float
    final_drift_m: float | None

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return asdict(self)


def path_length(xy: np.ndarray) -> float:
    """Length of a polyline in metres."""
    xy = np.asarray(xy, dtype=float)
    return float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0


def mean_jerk(times: np.ndarray, linear: np.ndarray, angular: np.ndarray) -> float:
    """Mean magnitude of the second derivative of the commanded velocities (the paper's smoothness).

    Commands are what the controller decides, so jerk is taken on them, not on the body's response.
    """
    t = np.asarray(times, dtype=float)
    if len(t) < 3:
        return 0.0
    velocity = np.stack([np.asarray(linear, float), np.asarray(angular, float)], axis=1)
    dt = np.diff(t)
    keep = dt > 1e-6
    if keep.sum() < 2:
        return 0.0
    t, velocity = np.concatenate([[t[0]], t[1:][keep]]), np.concatenate([velocity[:1], velocity[1:][keep]])
    acceleration = np.diff(velocity, axis=0) / np.diff(t)[:, None]
    mid = 0.5 * (t[1:] + t[:-1])
    jerk = np.diff(acceleration, axis=0) / np.diff(mid)[:, None]
    return float(np.linalg.norm(jerk, axis=1).mean())


def summarise_run(success: bool, interventions: int, times: np.ndarray, true_xy: np.ndarray,
                  linear_cmd: np.ndarray, angular_cmd: np.ndarray,
                  final_drift_m: float | None = None, command_times: np.ndarray | None = None) -> RunMetrics:
    """Metrics of one run; drift is the final distance between the localiser's estimate and the truth.

    Commands may be sampled at their own times (`command_times`); by default they share the pose times.
    """
    length = path_length(true_xy)
    duration = float(times[-1] - times[0]) if len(times) > 1 else 0.0
    jerk = mean_jerk(times if command_times is None else command_times, linear_cmd, angular_cmd)
    return RunMetrics(
        success=bool(success), interventions=int(interventions), execution_time_s=duration,
        path_length_m=length, mean_jerk=jerk,
        interventions_per_100m=100.0 * interventions / length if length > 0 else 0.0,
        final_drift_m=None if final_drift_m is None else float(final_drift_m))


def aggregate(runs: list[RunMetrics]) -> dict[str, float]:
    """Success rate and averages over trials, as the paper's tables report them."""
    if not runs:
        return {'trials': 0}
    successful = [r for r in runs if r.success] or runs
    total_length = sum(r.path_length_m for r in runs)
    return {
        'trials': len(runs),
        'success_rate': sum(r.success for r in runs) / len(runs),
        'mean_interventions': float(np.mean([r.interventions for r in runs])),
        'mean_execution_time_s': float(np.mean([r.execution_time_s for r in successful])),
        'mean_jerk': float(np.mean([r.mean_jerk for r in runs])),
        'interventions_per_100m': 100.0 * sum(r.interventions for r in runs) / total_length if total_length else 0.0,
    }
