"""One closed-loop trial in the simulator, faster than real time and without ROS.

The planner side (its route, its maps, the believed pose) may differ from the world (a scaled or
sketched map, drifting odometry): the route and intentions come from what the planner knows,
while interventions, success and distances are judged on a reference path in the true world.
A collision or 5 s without progress is an intervention: the robot is put back on the reference
path a little ahead (past whatever blocked it) and the run goes on.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from intentionnet_common.geometry import Pose2D, wrap_angle
from intentionnet_eval.baselines.path import PathFollower
from intentionnet_eval.intervention import InterventionMonitor, InterventionPolicy
from intentionnet_eval.metrics import RunMetrics, summarise_run
from intentionnet_eval.suites.drivers import Observation, scan_of

if TYPE_CHECKING:
    from intentionnet_planner.intentions.tracker import IntentionTracker, TrackerState

TRANSFER_M = 1.5   # an intervention this close to the end of a leg that goes on elsewhere passes the Exit


@dataclass(frozen=True)
class TrialSettings:
    """Limits and the intervention rule of a trial (config/eval.yaml `trial`)."""

    goal_radius_m: float = InterventionPolicy().goal_tolerance_m   # where the demo's operator calls it reached
    min_speed_mps: float = 0.2        # time limit = reference length / min_speed + slack
    time_slack_s: float = 60.0
    stuck_time_s: float = 5.0
    stuck_radius_m: float = 0.3
    resume_ahead_m: float = 1.0
    lpe_size_px: int = 64
    lpe_width_m: float = 20.0
    off_route_m: float = 0.0          # > 0: straying this far from the route is an intervention too (section 7)


@dataclass(frozen=True)
class ReferenceLeg:
    """A stretch of the route in the true world, on one layer (what a human would put the robot back on)."""

    layer: str
    polyline: np.ndarray


class Localisation(Protocol):
    """Where the robot believes it is, in the planner's frames."""

    def reset(self, sim) -> None: ...
    def estimate(self, sim) -> tuple[str, Pose2D]: ...
    def after_step(self, sim, info) -> None: ...
    def after_teleport(self, sim, odometry_before: Pose2D) -> None: ...
    def after_transfer(self, sim, layer: str, pose: Pose2D) -> None: ...


class ScenarioAgent(Protocol):
    """Something in the world that acts during a trial (an adversarial pedestrian, a row of bins)."""

    def reset(self, sim) -> None: ...
    def before_step(self, sim) -> None: ...
    def after_step(self, sim, info) -> None: ...
    def on_intervention(self, sim) -> None: ...
    def summary(self) -> dict[str, Any]: ...


class TruthLocalisation:
    """Perfect localisation on a correct map (the paper's simulation and its LiDAR-localised runs)."""

    def reset(self, sim) -> None:
        """Nothing to set up."""

    def estimate(self, sim) -> tuple[str, Pose2D]:
        """The true layer and pose."""
        layer, pose, _ = sim.ground_truth()
        return layer, pose

    def after_step(self, sim, info) -> None:
        """Nothing to integrate."""

    def after_teleport(self, sim, odometry_before: Pose2D) -> None:
        """The truth follows the robot by itself."""

    def after_transfer(self, sim, layer: str, pose: Pose2D) -> None:
        """The truth follows the robot by itself."""


class OdometryLocalisation:
    """The project's localiser on odometry alone: anchored at the start (and at every Exit) in the planner's frame.

    `exits` maps (exit id, layer) to where that Exit lies in the layer (a door has a floor-plan and a UTM position).
    `same_frames`: the planner's frames are the world's (a correct site), so drift can be measured.
    """

    def __init__(self, start_layer: str, start_pose: Pose2D,
                 exits: dict[tuple[str, str], tuple[float, float]] | None = None, same_frames: bool = False):
        self.start_layer, self.start_pose, self.exits = start_layer, start_pose, exits or {}
        self.same_frames = same_frames

    def reset(self, sim) -> None:
        """A fresh localiser, told where the robot starts on the planner's map."""
        from intentionnet_localiser.localiser import Localiser

        self.localiser = Localiser()
        self.localiser.anchor(self.start_layer, self.start_pose, 0.5)
        self._stamp = sim.time
        self._odometry = sim.odometry()[0]
        self.localiser.update_odometry(self._stamp, self._odometry)

    def estimate(self, sim) -> tuple[str, Pose2D]:
        """The localiser's layer and pose."""
        return self.localiser.layer, self.localiser.pose

    def after_step(self, sim, info) -> None:
        """Feed odometry; re-anchor at the Exit the robot has just gone through (stairs, linkway, door)."""
        heading_before, odometry_before = self.localiser.pose.yaw, self._odometry
        self._feed(sim)
        crossed = None
        if info.portal is not None:
            crossed = (info.portal[1], info.layer)
        elif info.layer_change is not None:
            crossed = (self._door(sim), info.layer)
        if crossed in self.exits:
            from intentionnet_localiser.localiser import ExitCrossing

            x, y = self.exits[crossed]
            turned = wrap_angle(self._odometry.yaw - odometry_before.yaw)   # odometry felt the turn on the stairs
            self.localiser.cross_exit(ExitCrossing(crossed[0], crossed[1], x, y, heading_before + turned))
            self._feed(sim)

    def after_transfer(self, sim, layer: str, pose: Pose2D) -> None:
        """The operator carried the robot through an Exit: it knows where that Exit is on the next layer."""
        self.localiser.anchor(layer, pose, self.localiser.position_std_m)
        self._feed(sim)

    def after_teleport(self, sim, odometry_before: Pose2D) -> None:
        """Odometry saw the hand-made move as if walked: apply it at once (not as an odometry reset)."""
        moved = self.localiser.pose.compose(odometry_before.between(sim.odometry()[0]))
        self.localiser.anchor(self.localiser.layer, moved, self.localiser.position_std_m)
        self._feed(sim)

    def _feed(self, sim) -> None:
        """One odometry reading, with a strictly increasing stamp."""
        self._stamp = max(sim.time, self._stamp + 1e-3)
        self._odometry = sim.odometry()[0]
        self.localiser.update_odometry(self._stamp, self._odometry)

    @staticmethod
    def _door(sim) -> str | None:
        """The outdoors Exit the robot stands at (the one whose floor-plan position is nearest to it)."""
        here = sim.world_pose()
        best = None
        for exit_id, map_id, x, y in sim.world.layer_exits:
            local = sim.world.layers[map_id].from_world_pose(here)
            distance = math.hypot(local.x - x, local.y - y)
            if best is None or distance < best[0]:
                best = (distance, exit_id)
        return best[1] if best else None


@dataclass
class TrialResult:
    """One trial: its metrics, what the agents counted and the samples the plots need."""

    metrics: RunMetrics
    reached: bool
    collisions: int
    wall_time_s: float
    agents: dict[str, Any]
    layers: list[str]
    true_xy: np.ndarray            # layer frame
    world_xy: np.ndarray
    believed_xy: np.ndarray
    interventions_at: list[tuple[float, float]] = field(default_factory=list)

    aborted: str | None = None     # why the trial had to stop early (nowhere to put the robot back)
    max_drift_m: float | None = None

    def summary(self) -> dict[str, Any]:
        """JSON-ready scalars."""
        return {**self.metrics.to_dict(), 'reached': self.reached, 'collisions': self.collisions,
                'wall_time_s': round(self.wall_time_s, 2), 'aborted': self.aborted, 'max_drift_m': self.max_drift_m,
                **self.agents}


@dataclass
class PlannerSide:
    """What the planner knows: its route, its maps (for LPE images) and its configuration."""

    route: Any
    grids: dict[str, Any]
    config: Any


def run_trial(sim, planner: PlannerSide, reference: Sequence[ReferenceLeg], start: Pose2D, driver,
              localisation: Localisation, settings: TrialSettings,
              agents: Sequence[ScenarioAgent] = (), *, noise_seed: Sequence[int]) -> TrialResult:
    """Drive from `start` (true frame, first reference layer) until the true goal, the time limit, or forever stuck;
    the odometry and GPS errors restart from NOISE_SEED, so every controller meets the same errors on a trial."""
    from intentionnet_planner.intentions.tracker import IntentionTracker

    policy = InterventionPolicy(settings.stuck_time_s, settings.stuck_radius_m, settings.resume_ahead_m)
    monitors = [InterventionMonitor(leg.polyline, policy) for leg in reference]
    # Monotone progress on each reference leg: a tour that passes its goal early goes on, and interventions
    # put the robot back ahead of where it got to, never at an earlier pass of the same place. It is searched as far
    # ahead as the planner's tracker searches its own: with a shorter window, a robot that turns back a little before
    # the end of a dead end (task d's rooms) leaves the judge behind on the way in while the tracker follows it out
    # and at the goal says `stop`.
    progress = [PathFollower(leg.polyline, planner.config.progress_window_m) for leg in reference]
    length = sum(float(np.linalg.norm(np.diff(leg.polyline, axis=0), axis=1).sum()) for leg in reference)
    limit_s = length / settings.min_speed_mps + settings.time_slack_s
    goal_layer = reference[-1].layer
    sim.reseed(*noise_seed)
    sim.reset(reference[0].layer, start)
    localisation.reset(sim)
    for agent in agents:
        agent.reset(sim)
    driver.reset()
    tracker = IntentionTracker(planner.route, planner.config)
    dt = float(sim.config['dt_s'])
    log = _Samples()
    leg_index, collisions, reached = 0, 0, False
    wall_start = time.monotonic()
    while sim.time < limit_s:
        true_layer, true_pose, _ = sim.ground_truth()
        off_route = False
        if true_layer == reference[leg_index].layer:
            away = progress[leg_index].update(true_pose.x, true_pose.y)
            off_route = 0.0 < settings.off_route_m < away
        if true_layer == goal_layer and leg_index == len(reference) - 1 and \
                progress[-1].arrived(true_pose.x, true_pose.y, settings.goal_radius_m):
            reached = True
            break
        layer, pose = localisation.estimate(sim)
        state = tracker.update(layer, pose.x, pose.y, pose.yaw)
        obs = _observe(sim, planner, driver.needs, settings, layer, pose, state, tracker.leg.path, log, dt)
        linear, angular = driver.act(obs)
        for agent in agents:
            agent.before_step(sim)
        info = sim.step(float(linear), float(angular))
        localisation.after_step(sim, info)
        for agent in agents:
            agent.after_step(sim, info)
        collisions += int(info.collision)
        log.add(sim, info, pose, linear, angular)
        if getattr(localisation, 'same_frames', False):
            log.drift.append(_drift(sim, localisation))
        if leg_index + 1 < len(reference) and info.layer != reference[leg_index].layer \
                and info.layer == reference[leg_index + 1].layer:
            leg_index += 1
        if info.layer != reference[leg_index].layer:
            continue
        reset = monitors[leg_index].update(info.time, info.pose, info.collision or off_route)
        if reset is not None:
            for agent in agents:
                agent.on_intervention(sim)
            try:
                if leg_index + 1 < len(reference) and \
                        progress[leg_index].length_m - progress[leg_index].progress_m < TRANSFER_M:
                    leg_index += 1   # stuck at an Exit: the operator takes it through to the next layer
                    _intervene(sim, progress[leg_index], reference[leg_index], 0.5, localisation, driver, tracker,
                               log, transfer=True)
                else:
                    _intervene(sim, progress[leg_index], reference[leg_index], settings.resume_ahead_m,
                               localisation, driver, tracker, log)
            except NoFreePoseError as exc:
                log.aborted = str(exc)
                break
    interventions = sum(m.count for m in monitors)
    metrics = summarise_run(reached and interventions == 0, interventions, np.asarray(log.times),
                            log.world_xy_array(), np.asarray(log.linear), np.asarray(log.angular))
    if getattr(localisation, 'same_frames', False):
        metrics = replace(metrics, final_drift_m=_drift(sim, localisation))
    return TrialResult(metrics, reached, collisions, time.monotonic() - wall_start,
                       {k: v for agent in agents for k, v in agent.summary().items()}, log.layers,
                       np.asarray(log.true_xy).reshape(-1, 2), log.world_xy_array(),
                       np.asarray(log.believed_xy).reshape(-1, 2), log.interventions, log.aborted,
                       max(log.drift) if log.drift else None)


def _drift(sim, localisation: Localisation) -> float:
    """How far the believed pose is from the truth, in metres (world frame)."""
    layer, pose = localisation.estimate(sim)
    believed, true = sim.world.layers[layer].to_world_pose(pose), sim.world_pose()
    return math.hypot(believed.x - true.x, believed.y - true.y)


def _observe(sim, planner: PlannerSide, needs: frozenset[str], settings: TrialSettings, layer: str, pose: Pose2D,
             state: TrackerState, leg_path: np.ndarray, log: _Samples, dt: float) -> Observation:
    """Compute only what the driver uses (rendering and LPE images cost the most)."""
    images = sim.render() if 'images' in needs else None
    scan = scan_of(sim) if 'scan' in needs else None
    lpe = None
    if 'lpe' in needs:
        from intentionnet_planner.intentions.lpe import render_lpe

        past = np.asarray(log.believed_xy[-200:]).reshape(-1, 2)
        lpe = render_lpe(planner.grids.get(layer), pose, past, leg_path, size_px=settings.lpe_size_px,
                         width_m=settings.lpe_width_m)
    return Observation(sim.time, dt, layer, pose, state.word, leg_path, images, lpe, scan, state.turning_round)


def _intervene(sim, progress: PathFollower, leg: ReferenceLeg, ahead_m: float, localisation: Localisation,
               driver, tracker: IntentionTracker, log: _Samples, transfer: bool = False) -> None:
    """Put the robot back on the reference path a little ahead of its progress, where it fits, facing along it
    (`transfer`: onto the next leg's layer, through the Exit it was stuck at), and the planner's tracker with it:
    carried back into a dead end it skipped, the robot is told the way from there, not `stop`."""
    s = min(progress.progress_m + ahead_m, progress.length_m)
    x, y = progress.point_at(s)
    pose = free_pose_along(sim, leg, s, Pose2D(float(x), float(y), progress.heading_at(s)))
    odometry_before = sim.odometry()[0]
    sim.teleport(leg.layer, pose)
    if transfer:
        localisation.after_transfer(sim, leg.layer, pose)
    else:
        localisation.after_teleport(sim, odometry_before)
    log.interventions.append((pose.x, pose.y))
    layer, believed = localisation.estimate(sim)
    if layer == tracker.leg.layer:
        tracker.relocate(believed.x, believed.y, believed.yaw)
    driver.intervened(believed)
    progress.progress_m = s
    progress.update(pose.x, pose.y)


class NoFreePoseError(RuntimeError):
    """Nowhere near the reference path fits the robot: the trial cannot go on."""


def free_pose_along(sim, leg: ReferenceLeg, s: float, first: Pose2D, step_m: float = 0.25,
                    max_ahead_m: float = 60.0) -> Pose2D:
    """The first collision-free pose on the reference path from `first` onwards (a human walks it past the block).

    Off the path by up to 2 m and turned by up to 0.8 rad when the body does not fit on it (tight doors, stairs),
    and as far ahead as it takes where the map's path runs through something solid (an OSM footway through a
    building the simulator walls in).
    """
    if sim.collision_at(leg.layer, first) is None:
        return first
    path = leg.polyline
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    for ahead in np.concatenate([np.arange(0.0, max_ahead_m + 1e-9, step_m), -np.arange(step_m, 2.0, step_m)]):
        at = float(np.clip(s + ahead, 0.0, cumulative[-1]))
        x, y = np.interp(at, cumulative, path[:, 0]), np.interp(at, cumulative, path[:, 1])
        index = int(np.clip(np.searchsorted(cumulative, at) - 1, 0, len(path) - 2))
        heading = math.atan2(*(path[index + 1] - path[index])[::-1])
        for lateral in (0.0, 0.3, -0.3, 0.6, -0.6, 1.0, -1.0, 1.5, -1.5, 2.0, -2.0):
            for turn in (0.0, 0.4, -0.4, 0.8, -0.8):
                candidate = Pose2D(float(x - math.sin(heading) * lateral), float(y + math.cos(heading) * lateral),
                                   heading + turn)
                if sim.collision_at(leg.layer, candidate) is None:
                    return candidate
    raise NoFreePoseError(f'no free pose within {max_ahead_m} m of the reference path of layer {leg.layer!r} '
                       f'near ({first.x:.1f}, {first.y:.1f})')


class _Samples:
    """What is logged every step."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.layers: list[str] = []
        self.true_xy: list[tuple[float, float]] = []
        self.world_xy: list[tuple[float, float]] = []
        self.believed_xy: list[tuple[float, float]] = []
        self.linear: list[float] = []
        self.angular: list[float] = []
        self.interventions: list[tuple[float, float]] = []
        self.aborted: str | None = None
        self.drift: list[float] = []

    def add(self, sim, info, believed: Pose2D, linear: float, angular: float) -> None:
        """One step."""
        world = sim.world_pose()
        self.times.append(info.time)
        self.layers.append(info.layer)
        self.true_xy.append((info.pose.x, info.pose.y))
        self.world_xy.append((world.x, world.y))
        self.believed_xy.append((believed.x, believed.y))
        self.linear.append(float(linear))
        self.angular.append(float(angular))

    def world_xy_array(self) -> np.ndarray:
        """World-frame positions (N x 2)."""
        return np.asarray(self.world_xy, dtype=float).reshape(-1, 2)
