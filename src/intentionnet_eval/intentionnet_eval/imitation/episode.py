"""One closed-loop episode in the simulator: who drives (expert, policy or a DAgger mix), who labels, what is recorded.

The intention comes from the planner's IntentionTracker fed the true pose (an operator pressing
buttons) or the drifting odometry anchored at the start (the robot on its own); when the tracker finds the
robot off the route, a way back onto it is planned from the believed pose, as the planner node replans. A collision, 5 s
without progress or, on open ground where no wall stops it, straying off the path is an intervention:
the robot is put back on the route and goes on.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_controller.controller_core import TURN_SIDES, ControllerCore
from intentionnet_eval.imitation.expert import DartConfig, DartNoise, ExpertConfig, ExpertDriver
from intentionnet_eval.imitation.localisers import make_localiser
from intentionnet_eval.imitation.routes import RoutePlan, RouteSampler
from intentionnet_eval.imitation.worlds import World
from intentionnet_eval.intervention import InterventionPolicy, reached
from intentionnet_eval.suites.drivers import BaselineDriver, Observation, scan_of
from intentionnet_localiser.scan_matcher import ScanMatchConfig

if TYPE_CHECKING:
    from intentionnet_planner.intentions.tracker import TrackerState

DRIVERS = ('expert', 'policy', 'mixture', 'baseline')
TELEPORT_GAP_S = 1.0       # recorded time skips this much at an intervention, so datasets split there
FINISH_WINDOW_M = 3.0      # the goal counts only once the route is driven to within this of its end
APPROACH_S = 8.0           # an intervention's entry keeps the true poses of this much drive before it (close-ups)
APPROACH_STEP = 5          # ... every this many steps
ROUTE_BEHIND_M, ROUTE_AHEAD_M = 8.0, 4.0   # ... and the route this far either side of the progress, every 0.5 m
_INTERVENTION_KEYS = {f.name for f in fields(InterventionPolicy)}


@dataclass
class EpisodeSettings:
    """How an episode runs; every value comes from config/imitation.yaml's `episode` section."""

    driver: str = 'expert'
    dart_scale: float = 1.0            # expert driver: DART noise on the executed command (0: none)
    expert_share: float = 0.0          # mixture: share of time the expert's own command is executed
    expert_block_s: float = 2.0        # mixture: the executor is redrawn every this many seconds
    localisation: str = 'truth'        # truth | odometry | scan: what the tracker and LPE are fed (scan: odometry
                                       # corrected by matching the scan on the map)
    scan_match_period_s: float = 0.1   # scan: how often the scan is matched (simulated time)
    min_speed_mps: float = 0.25        # time limit = length / min_speed + slack
    time_slack_s: float = 30.0
    stop_hold_s: float = 1.5           # recorded standing still with `stop` at the goal
    arrival_hold_s: float = 10.0       # within the goal tolerance, the run ends at most this much later
    goal_radius_m: float = 1.0         # standing this near the goal (GoalWatch)
    off_path_m: float = 2.0            # open ground: this far from the route is an intervention
    replan: bool = True                # off the route (the tracker's rule), plan again from the believed pose,
    replan_interval_s: float = 2.0     # at most this often, as the planner node does, back onto the route
    rejoin_ahead_m: float = 5.0        # this far ahead of the progress made along it (the course is not cut short)
    tight_arc_radius_m: float = 0.0    # a learned policy's arcs tighter than this are turned on the spot
    turn_round_radps: float = 0.0      # while the tracker turns the robot round: on the spot at this rate (0: the net)
    mirror_average: bool = False       # a policy's command averaged with its mirrored scene's (the runner loads it)
    record_lpe: bool = False
    lpe_size_px: int = 64
    lpe_width_m: float = 20.0
    expert_follows: str = 'truth'      # truth | estimate: the pose the expert follows the route from
    intervention: InterventionPolicy = field(default_factory=InterventionPolicy)   # stuck, and lost as the demo's
    expert: ExpertConfig = field(default_factory=ExpertConfig)                     # operator (episode section)
    dart: DartConfig = field(default_factory=DartConfig)
    scan_matching: ScanMatchConfig = field(default_factory=ScanMatchConfig)

    @classmethod
    def from_config(cls, episode: dict[str, Any], expert: dict[str, Any], dart: dict[str, Any],
                    scan_matching: dict[str, Any] | None = None, **overrides: Any) -> EpisodeSettings:
        """From the checked config sections, with per-call overrides (driver, shares); the section's intervention
        keys (stuck_time_s, lost_*) make the intervention rule."""
        values = {**episode, **overrides}
        rule = InterventionPolicy.from_mapping(values)
        return cls(**{k: v for k, v in values.items() if k not in _INTERVENTION_KEYS}, intervention=rule,
                   expert=ExpertConfig(**expert), dart=DartConfig(**dart),
                   scan_matching=ScanMatchConfig(**(scan_matching or {})))


@dataclass
class EpisodeResult:
    """What happened: success, interventions, collisions, distances and the samples metrics need."""

    world: str
    route_length_m: float
    turns: int
    success: bool
    reached_goal: bool
    interventions: int
    collisions: int
    steps: int
    sim_time_s: float
    wall_time_s: float
    driven_m: float
    intention_counts: dict[str, int]
    times: np.ndarray
    true_xy: np.ndarray
    estimated_xy: np.ndarray
    commands: np.ndarray
    bag: str | None = None
    events: list[dict[str, Any]] = field(default_factory=list)   # one per intervention: where, why, doing what
    final_goal_distance_m: float | None = None                   # where it ended: short of the goal, or at it
    replans: int = 0                                             # routes planned again after leaving the route

    def metrics(self):
        """The project's RunMetrics of this episode (jerk on the executed commands, drift at the end)."""
        from intentionnet_eval.metrics import summarise_run

        drift = float(np.linalg.norm(self.estimated_xy[-1] - self.true_xy[-1])) if len(self.true_xy) else None
        return summarise_run(self.success, self.interventions, self.times, self.true_xy,
                             self.commands[:, 0], self.commands[:, 1], drift)

    def summary(self) -> dict[str, Any]:
        """JSON-ready scalars (no sample arrays), with the project's metrics."""
        metrics = self.metrics()
        return {'world': self.world, 'route_length_m': round(self.route_length_m, 2), 'turns': self.turns,
                'success': self.success, 'reached_goal': self.reached_goal, 'interventions': self.interventions,
                'collisions': self.collisions, 'steps': self.steps, 'sim_time_s': round(self.sim_time_s, 2),
                'wall_time_s': round(self.wall_time_s, 2), 'driven_m': round(self.driven_m, 2),
                'intentions': self.intention_counts, 'mean_jerk': round(metrics.mean_jerk, 4),
                'interventions_per_100m': round(100.0 * self.interventions / max(self.route_length_m, 1e-6), 3),
                'final_drift_m': None if metrics.final_drift_m is None else round(metrics.final_drift_m, 3),
                'final_goal_distance_m': self.final_goal_distance_m, 'replans': self.replans, 'bag': self.bag,
                'interventions_log': self.events}


class GoalWatch:
    """When a run is over at its goal (once the route is driven to within FINISH_WINDOW_M of its end). Within
    goal_radius_m the robot stands (the expert's label is zero) and is recorded so with `stop` for stop_hold_s.
    Within the rule's goal tolerance, in sight of the goal, an operator calls it reached, as the demo does: the
    planner said stop from the drifting pose, which is a metre or two off. The run then goes on for at most
    arrival_hold_s, so the expert still drives the last metre and stands; nothing more is an intervention or a
    collision."""

    def __init__(self, goal: np.ndarray, settings: EpisodeSettings, grid):
        self.goal = (float(goal[0]), float(goal[1]))
        self.settings, self.grid = settings, grid
        self.standing = self.reached = False
        self.stand_left, self.arrival_left = settings.stop_hold_s, settings.arrival_hold_s

    def update(self, pose: Pose2D, expert: ExpertDriver) -> None:
        """Note standing at the goal and arriving there (both last)."""
        if expert.length_m - expert.progress_m >= FINISH_WINDOW_M:
            return
        here = (pose.x, pose.y)
        self.standing = self.standing or math.dist(here, self.goal) < self.settings.goal_radius_m
        self.reached = self.reached or self.standing or reached(here, self.goal,
                                                                self.settings.intervention.goal_tolerance_m, self.grid)

    def count_down(self, dt: float) -> bool:
        """Whether the run is over after this step: the stand recorded, or the wait after arriving spent."""
        if self.standing:
            self.stand_left -= dt
        if self.reached:
            self.arrival_left -= dt
        return self.stand_left <= 0.0 or self.arrival_left <= 0.0


class Episode:
    """Runs one route on one simulated world; reusable simulator and route sampler per world."""

    def __init__(self, world: World, sim, sampler: RouteSampler, settings: EpisodeSettings,
                 planner_config, rng: np.random.Generator):
        self.world = world
        self.sim = sim
        self.sampler = sampler
        self.settings = settings
        self.planner_config = planner_config
        self.rng = rng

    def run(self, route: RoutePlan, policy=None, recorder=None) -> EpisodeResult:
        """Drive the route once; the recorder (if any) gets the expert's label for every frame."""
        from intentionnet_eval.intervention import InterventionMonitor, ProgressWatch, RouteProgress
        from intentionnet_planner.intentions.tracker import IntentionTracker

        s = self.settings
        if s.driver not in DRIVERS:
            raise ValueError(f'episode driver must be one of {", ".join(DRIVERS)}, got {s.driver!r}')
        if s.driver != 'expert' and policy is None:
            raise ValueError(f'the {s.driver} driver needs a policy')
        layer = self.world.name
        tracker = IntentionTracker(self._planned(route.polyline), self.planner_config)
        following = route.polyline     # the route now followed: the sampled one until a replan
        course = RouteProgress(route.polyline)   # how far along the sampled route the robot believes it is
        last_replan = -math.inf
        robot = self.sim.world.config['robot']
        expert = ExpertDriver(route.polyline, self.sampler.clearance_at, s.expert, people_at=self._people_at,
                              body_m=(robot['length_m'], robot['width_m']))
        noise = DartNoise(s.dart, self.rng, s.dart_scale if s.driver == 'expert' else 0.0)
        monitor = InterventionMonitor(route.polyline, s.intervention)
        watch = ProgressWatch(s.intervention)
        start = Pose2D(float(route.polyline[0, 0]), float(route.polyline[0, 1]), _heading(route.polyline, 0))
        start = self._free_pose(layer, start)   # a narrow floor-plan corridor may not fit the body along the route
        self.sim.reset(layer, start)
        localiser = make_localiser(s.localisation, self.sim, start, self.world, s.scan_matching,
                                   s.scan_match_period_s)
        if policy is not None:
            policy.reset()
        controller = policy if policy is None or _is_baseline(policy) else ControllerCore(
            policy, math.inf, 0.0, tight_arc_radius_m=s.tight_arc_radius_m, turn_round_radps=s.turn_round_radps)
        dt = float(self.sim.config['dt_s'])
        limit_s = route.length_m / s.min_speed_mps + s.time_slack_s
        log = _Log()
        use_expert = s.driver == 'expert'
        clock_offset = 0.0
        finish = GoalWatch(route.polyline[-1], s, self.world.grid)
        past: list[tuple[float, float]] = []
        wall_start = time.monotonic()
        while self.sim.time < limit_s:
            _, pose, _ = self.sim.ground_truth()
            if localiser:
                localiser.update()
            estimate = localiser.estimate() if localiser else pose
            state = tracker.update(layer, estimate.x, estimate.y, estimate.yaw)
            course.update(np.array([estimate.x, estimate.y]))
            if state.off_route and s.replan and self.sim.time - last_replan >= s.replan_interval_s:
                last_replan = self.sim.time
                replanned = self._rejoin(estimate, course)
                if replanned is not None:
                    following = replanned
                    tracker = IntentionTracker(self._planned(following), self.planner_config)
                    expert.follow(following)
                    monitor.follow(following)
                    log.replans += 1
                    state = tracker.update(layer, estimate.x, estimate.y, estimate.yaw)
            word = state.word
            finish.update(pose, expert)
            believed = estimate if s.expert_follows == 'estimate' else None
            label = (0.0, 0.0) if finish.standing else expert.command(pose, dt, _turn_side(state), believed)
            needs_images = recorder is not None or (policy is not None and not use_expert and not _is_baseline(policy))
            images = self.sim.render() if needs_images else None
            lpe = self._lpe(estimate, past, following) if (s.record_lpe and needs_images) or _is_lpe(policy) else None
            if s.driver == 'mixture' and int(self.sim.time / s.expert_block_s) != int((self.sim.time - dt) /
                                                                                      s.expert_block_s):
                use_expert = self.rng.random() < s.expert_share
            executed = (noise(*label, dt, partial(expert.room_to_turn, pose)) if use_expert
                        else self._act(controller, images, lpe, state, estimate, following, dt))
            if recorder is not None:
                odom_pose, odom_velocity = self.sim.odometry()
                recorder.write_step(self.sim.time + clock_offset, images, word, label, odom_pose,
                                    (float(odom_velocity[0]), float(odom_velocity[2])), lpe)
            log.add(self.sim.time, pose, estimate, executed, word)
            past.append((estimate.x, estimate.y))
            if finish.count_down(dt):
                break
            info = self.sim.step(*executed)
            log.collisions += int(info.collision and not finish.reached)   # at the goal nothing counts any more
            strayed = self.world.walkways is not None and _off_route_m(info.pose, expert) > s.off_path_m
            # At the goal the hold only records: nothing is left for an operator to do.
            lost = not finish.reached and watch.update(info.time, expert.length_m - expert.progress_m)
            reset_pose = None if finish.reached else monitor.update(info.time, info.pose, info.collision or strayed,
                                                                    lost)
            if reset_pose is not None:
                watch.restart()
                log.events.append(self._event(info, state, executed, expert, strayed, lost) | log.approach(
                    info.pose, _route_near(expert), dt))
                # Back onto the route just ahead of the progress made (the monitor's global nearest point
                # could jump to a later stretch that passes close by, skipping part of the route).
                resume_s = expert.progress_m + monitor.last_resume_ahead_m
                reset_pose = self._free_pose(layer, expert.route_pose(resume_s))
                self.sim.teleport(layer, reset_pose)
                expert.reset(resume_s)
                if localiser:
                    localiser.anchor(reset_pose)
                if policy is not None:
                    policy.reset()
                clock_offset += TELEPORT_GAP_S
                log.teleported()
        return log.result(self.world.name, route, monitor.count, self.sim.time, time.monotonic() - wall_start,
                          reached=finish.reached)

    def _event(self, info, state: TrackerState, executed: tuple[float, float], expert: ExpertDriver,
               strayed: bool, lost: bool) -> dict[str, Any]:
        """Why the operator stepped in (a contact, straying off the path, getting no closer, being stuck), and what
        the robot was told and doing."""
        on_route = expert.route_pose(expert.progress_m)
        route_point = np.array([[on_route.x, on_route.y]])
        cause = ((info.contact or 'wall') if info.collision else 'off_path' if strayed else 'lost' if lost
                 else 'stuck')
        obstacle = self.sim.world.obstacles.get(cause)
        return {'t': round(info.time, 1), 'x': round(info.pose.x, 2), 'y': round(info.pose.y, 2),
                'cause': cause, 'kind': obstacle.kind if obstacle else cause, 'word': state.word,
                'turning_round': state.turning_round,
                'linear_mps': round(float(executed[0]), 2), 'angular_radps': round(float(executed[1]), 2),
                'route_s_m': round(expert.progress_m, 1),
                'off_route_m': round(math.hypot(info.pose.x - on_route.x, info.pose.y - on_route.y), 2),
                'route_clearance_m': round(float(self.sampler.clearance_at(route_point)[0]), 2)}

    def _people_at(self, points: np.ndarray) -> np.ndarray:
        """Distance from world points to the nearest walking person's edge: what the operator sees move."""
        people = [o for o in self.sim.world.obstacles.values() if o.path is not None and o.layer == self.world.name]
        if not people:
            return np.full(len(points), np.inf)
        centres = np.array([(o.pose.x, o.pose.y) for o in people])
        radii = np.array([o.size[1] / 2 for o in people])
        return (np.linalg.norm(points[:, None, :] - centres[None], axis=2) - radii).min(axis=1)

    def _rejoin(self, estimate: Pose2D, course) -> np.ndarray | None:
        """From the believed pose back onto the sampled route a little ahead of the progress made, then along the rest
        of it: the whole course is still driven, as a mission through waypoints would be (None: no way back)."""
        s = min(course.s + self.settings.rejoin_ahead_m, course.length_m)
        target = course.pose_at(s)
        detour = self.sampler.route_between((estimate.x, estimate.y), (target.x, target.y))
        return None if detour is None else np.vstack([detour, course.remainder(s)[1:]])

    def _planned(self, polyline: np.ndarray):
        """The planner's route object for a polyline on this world, which the intention tracker follows."""
        from intentionnet_planner.search.route import RouteSegment, assemble_route

        return assemble_route([RouteSegment(self.world.name, 'intra', polyline)], self.planner_config)

    def _act(self, controller, images, lpe, state: TrackerState, estimate: Pose2D, following: np.ndarray,
             dt: float):
        """The driving controller's command: a learned policy sees the cameras and runs as the controller node runs
        it (on `stop` it stands still), a baseline sees the route and the scan."""
        word = state.word
        if isinstance(controller, ControllerCore):
            command = controller.drive(images, word, lpe, state.turning_round, self.sim.time)
            return command.linear, command.angular
        scan = scan_of(self.sim) if 'scan' in controller.needs else None
        return controller.act(Observation(self.sim.time, dt, self.world.name, estimate, word, following, scan=scan))

    def _free_pose(self, layer: str, pose: Pose2D) -> Pose2D:
        """A start or intervention pose on the route, turned or moved until the body fits (tight doors, furniture)."""
        for heading_offset in (0.0, 0.3, -0.3, 0.6, -0.6):
            candidate = Pose2D(pose.x, pose.y, pose.yaw + heading_offset)
            if self.sim.collision_at(layer, candidate) is None:
                return candidate
        return self.sim.free_pose_near(layer, pose.x, pose.y, pose.yaw)

    def _lpe(self, estimate: Pose2D, past: list[tuple[float, float]], following: np.ndarray) -> np.ndarray:
        """The LPE image at the believed pose: the map, where the robot has been, where the route goes."""
        from intentionnet_planner.intentions.lpe import render_lpe

        s = self.settings
        return render_lpe(self.world.grid, estimate, np.asarray(past[-200:]).reshape(-1, 2), following,
                          size_px=s.lpe_size_px, width_m=s.lpe_width_m)


def _turn_side(state: TrackerState) -> float:
    """+1 (left) or -1 (right) while the planner tells the robot to turn round, else 0."""
    return TURN_SIDES.get(state.word, 0.0) if state.turning_round else 0.0


def _route_near(expert: ExpertDriver) -> list[list[float]]:
    """The route round the expert's progress (ROUTE_BEHIND_M behind to ROUTE_AHEAD_M ahead), every 0.5 m."""
    s = np.arange(max(expert.progress_m - ROUTE_BEHIND_M, 0.0), min(expert.progress_m + ROUTE_AHEAD_M,
                                                                    expert.length_m), 0.5)
    return [[round(p.x, 2), round(p.y, 2)] for p in map(expert.route_pose, s)]


def _off_route_m(pose: Pose2D, expert: ExpertDriver) -> float:
    """How far the robot is from the route where its progress along it has got to."""
    on_route = expert.route_pose(expert.progress_m)
    return math.hypot(pose.x - on_route.x, pose.y - on_route.y)


def _is_lpe(policy) -> bool:
    """Whether a policy is steered by LPE images rather than DLM words."""
    return policy is not None and getattr(policy, 'intention_kind', 'dlm') == 'lpe'


def _is_baseline(policy) -> bool:
    """Whether the controller is a classical path follower rather than a learned policy."""
    return isinstance(policy, BaselineDriver)


def _heading(polyline: np.ndarray, index: int, ahead_m: float = 1.0) -> float:
    """Direction of the route from a point, looking a little ahead."""
    distance = np.linalg.norm(polyline[index:] - polyline[index], axis=1)
    far = index + int(np.argmax(distance >= ahead_m)) if (distance >= ahead_m).any() else len(polyline) - 1
    dx, dy = polyline[far] - polyline[index]
    return float(math.atan2(dy, dx))


class _Log:
    """Samples gathered during an episode."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.true_xy: list[tuple[float, float]] = []
        self.true_yaw: list[float] = []
        self.since_teleport = 0          # first step after the last intervention's teleport
        self.estimated_xy: list[tuple[float, float]] = []
        self.commands: list[tuple[float, float]] = []
        self.words: dict[str, int] = {}
        self.collisions = 0
        self.replans = 0
        self.events: list[dict[str, Any]] = []

    def add(self, t: float, pose: Pose2D, estimate: Pose2D, command: tuple[float, float], word: str) -> None:
        """One step."""
        self.times.append(t)
        self.true_xy.append((pose.x, pose.y))
        self.true_yaw.append(pose.yaw)
        self.estimated_xy.append((estimate.x, estimate.y))
        self.commands.append((float(command[0]), float(command[1])))
        self.words[word] = self.words.get(word, 0) + 1

    def teleported(self) -> None:
        """An intervention moved the robot: the next approach starts here."""
        self.since_teleport = len(self.times)

    def approach(self, contact: Pose2D, route_near: list[list[float]], dt: float) -> dict[str, Any]:
        """What a close-up of an intervention draws: the pose there (x, y, yaw), the true poses of the last
        APPROACH_S since the last teleport (every APPROACH_STEP steps, oldest first) and the route round it."""
        first = max(len(self.times) - round(APPROACH_S / dt), self.since_teleport)
        kept = range(len(self.times) - 1, first - 1, -APPROACH_STEP)[::-1]
        return {'yaw': round(contact.yaw, 3), 'route_near': route_near,
                'approach': [[round(self.true_xy[i][0], 2), round(self.true_xy[i][1], 2),
                              round(self.true_yaw[i], 3)] for i in kept]}

    def result(self, world: str, route: RoutePlan, interventions: int, sim_time: float, wall_time: float,
               reached: bool) -> EpisodeResult:
        """Assemble the episode's result."""
        true_xy = np.asarray(self.true_xy).reshape(-1, 2)
        steps = np.linalg.norm(np.diff(true_xy, axis=0), axis=1) if len(true_xy) > 1 else np.zeros(0)
        driven = float(steps[steps < 1.0].sum())   # teleports are not driving
        end = round(float(np.linalg.norm(true_xy[-1] - route.polyline[-1])), 2) if len(true_xy) else None
        return EpisodeResult(world, route.length_m, route.turns, reached and interventions == 0, reached,
                             interventions, self.collisions, len(self.times), sim_time, wall_time, driven,
                             dict(sorted(self.words.items())), np.asarray(self.times), true_xy,
                             np.asarray(self.estimated_xy).reshape(-1, 2), np.asarray(self.commands).reshape(-1, 2),
                             events=list(self.events), final_goal_distance_m=end, replans=self.replans)


def make_sim(world: World, sim_config: dict[str, Any], seed: int):
    """A simulator on the world's walls (or open ground) and furniture, appearance drawn from the seed."""
    from intentionnet_bridge.sim import SimWorld, SpotSim

    sim_world = SimWorld.from_grid(world.grid, seed=seed, scenario=world.scenario or None,
                                   indoor=world.walkways is None, walkways=world.walkways)
    return SpotSim(sim_world, {**sim_config, 'seed': seed})


def bag_name(index: int, world: str) -> str:
    """Episode bag folder name: sortable and saying which world."""
    return f'episode_{index:05d}_{world}'


def out_path(out_dir: Path, index: int, world: str) -> Path:
    """Where an episode's bag goes."""
    return Path(out_dir) / bag_name(index, world)
