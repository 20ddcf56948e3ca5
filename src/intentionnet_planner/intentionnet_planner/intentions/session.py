"""What the planner node does between messages, without ROS: goals, replans, tracking, crossings, LPE, status."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from intentionnet_common.geometry import Pose2D, wrap_angle
from intentionnet_planner.intentions.dlm import FORWARD, STOP
from intentionnet_planner.intentions.lpe import GpsBackground, render_lpe
from intentionnet_planner.intentions.tracker import IntentionTracker, TrackerState
from intentionnet_planner.search.config import UTM, PlannerConfig
from intentionnet_planner.search.route import Route
from intentionnet_planner.search.route_planner import RoutePlanner


@dataclass(frozen=True)
class PoseUpdate:
    """The outcome of one localisation pose."""

    state: TrackerState | None
    crossing: dict | None        # the plan/exit_crossed message, when an Exit was just passed
    off_route: bool              # the tracker asks for a replan


class PlannerSession:
    """One robot's plan on one site: the route, its tracker and the walked path."""

    def __init__(self, site, config: PlannerConfig, past_path_length_m: float = 30.0,
                 learn_edge_weights: bool = False):
        self.site = site
        self.config = config
        self.planner = RoutePlanner(site, config)
        self.past_path_length_m = past_path_length_m
        self.route: Route | None = None
        self.tracker: IntentionTracker | None = None
        self.goal = None
        self.start = None
        self.layer: str | None = None
        self.pose: Pose2D | None = None
        self.state: TrackerState | None = None
        self.last_crossed: str | None = None
        self.replans = 0
        self.past: deque[tuple[float, float]] = deque()
        self._past_length = 0.0
        self.learn_edge_weights = learn_edge_weights
        self.learned: list[tuple[str, str, float]] = []
        self._leg_walked = 0.0
        gps = site.gps_layer
        self._outdoors = GpsBackground(gps.buildings, gps.walkways) if gps is not None and gps.walkways else None

    def set_goal(self, goal) -> Route | None:
        """A new goal (a Place): plan now from the robot (or the start place), or once a pose arrives."""
        self.planner.check_place(goal, 'goal')
        self.goal = goal
        return self.replan() if self.origin() is not None else None

    def origin(self):
        """Where a plan starts: the latest pose, else the configured start place."""
        if self.pose is not None:
            from intentionnet_planner.maplite import Place

            return Place(self.layer, self.pose.x, self.pose.y)
        return self.start

    def replan(self) -> Route:
        """Plan from the origin to the goal and restart tracking; PlanningError when there is no route."""
        route = self.planner.plan(self.origin(), self.goal)
        self.route, self.tracker, self.state = route, IntentionTracker(route, self.config), None
        self.replans += 1
        if self.pose is not None:
            self.state = self.tracker.update(self.layer, self.pose.x, self.pose.y, self.pose.yaw)
        return route

    def update_pose(self, layer: str, pose: Pose2D) -> PoseUpdate:
        """Track one localisation pose (layer = map id or utm)."""
        if layer != self.layer:
            self.past.clear()
            self._past_length = 0.0
        previous_layer, previous_pose = self.layer, self.pose
        on_active_leg = self.tracker is not None and layer == self.tracker.leg.layer
        if on_active_leg and layer == previous_layer and previous_pose is not None:
            self._leg_walked += math.hypot(pose.x - previous_pose.x, pose.y - previous_pose.y)
        self.layer, self.pose = layer, pose
        self._remember(pose)
        if self.tracker is None:
            if self.goal is not None:
                self.replan()
            return PoseUpdate(self.state, None, False)
        self.state = self.tracker.update(layer, pose.x, pose.y, pose.yaw)
        crossing = None
        if self.state.crossed_exit is not None:
            self.last_crossed = self.state.crossed_exit
            crossing = self.crossing_message(previous_layer or layer, pose)
            self._learn_from_leg(self.tracker.leg_index - 1)
            self._leg_walked = 0.0
        return PoseUpdate(self.state, crossing, self.state.off_route)

    def crossing_message(self, old_layer: str, pose: Pose2D) -> dict:
        """{"exit", "layer", "x", "y", "yaw", "from"}: the robot's pose at the Exit in the layer it just entered,
        and the pose it was called from (so the localiser can carry the motion since)."""
        leg = self.tracker.leg
        x, y = (float(v) for v in leg.control[0])
        old_frame, new_frame = self._frame_in_utm(old_layer), self._frame_in_utm(leg.layer)
        if old_layer != leg.layer and old_frame is not None and new_frame is not None:
            yaw = wrap_angle(pose.yaw + old_frame.yaw - new_frame.yaw)
        else:
            yaw = self.tracker.exit_heading()
        seen = {'layer': old_layer, 'x': round(pose.x, 3), 'y': round(pose.y, 3), 'yaw': round(pose.yaw, 4)}
        return {'exit': leg.entry_exit, 'layer': leg.layer, 'x': round(x, 3), 'y': round(y, 3), 'yaw': round(yaw, 4),
                'from': seen}

    def _learn_from_leg(self, index: int) -> None:
        """An Exit-to-Exit leg on one floor plan just walked: fold its odometry length into that intra-map edge."""
        if not self.learn_edge_weights or index < 0:
            return
        leg = self.route.legs[index]
        following = leg.segment_indices[-1] + 1
        left_by = self.route.segments[following].from_exit if following < len(self.route.segments) else None
        graph = self.site.connectivity
        if leg.entry_exit is None or left_by is None or not graph.has_edge(leg.entry_exit, left_by):
            return
        if graph.edges[leg.entry_exit, left_by].get('kind') != 'intra':
            return
        walked = self._leg_walked + self.config.exit_reach_m  # the crossing is announced exit_reach_m early
        weight = self.site.record_walked_distance(leg.entry_exit, left_by, walked)
        self.planner.graph.edges[leg.entry_exit, left_by]['weight'] = weight
        self.learned.append((leg.entry_exit, left_by, walked))

    def _frame_in_utm(self, layer: str) -> Pose2D | None:
        """Where a layer's frame lies in UTM (None for an unplaced floor plan)."""
        if layer == UTM:
            return Pose2D(0.0, 0.0, 0.0)
        return self.site.map_to_utm(layer) if layer in self.site.local_maps else None

    def _remember(self, pose: Pose2D) -> None:
        """Keep the last past_path_length_m metres walked on this layer."""
        if self.past:
            step = math.dist(self.past[-1], (pose.x, pose.y))
            if step < 0.05:
                return
            self._past_length += step
        self.past.append((pose.x, pose.y))
        while len(self.past) > 2 and self._past_length > self.past_path_length_m:
            first = self.past.popleft()
            self._past_length -= math.dist(first, self.past[0])

    @property
    def word(self) -> str:
        """The DLM intention to issue now (stop without a route)."""
        if self.route is None:
            return STOP
        return self.state.word if self.state is not None else FORWARD

    @property
    def turning_round(self) -> bool:
        """Whether that word's left / right is a turn round towards a route behind the robot."""
        return bool(self.state and self.state.turning_round)

    def lpe(self, size_px: int, width_m: float) -> np.ndarray | None:
        """The LPE image at the current pose (None before the first pose). The blue route is the current leg's
        whole path, behind the robot as well as ahead, as in the images the LPE controller learnt from (the
        evaluation draws the whole route); the red history shows where the robot has left it."""
        if self.pose is None:
            return None
        grid = self.site.local_maps[self.layer].grid if self.layer in self.site.local_maps else self._outdoors
        planned = self.tracker.leg.path if self.state is not None and self.state.layer == self.layer else None
        past = np.array(self.past) if len(self.past) > 1 else None
        return render_lpe(grid, self.pose, past, planned, size_px, width_m)

    def status_values(self) -> dict[str, object]:
        """Key/values for ~/status."""
        state = self.state
        return {
            'active_layer': state.layer if state else (self.layer or ''),
            'pose_layer': self.layer or '',
            'intention': self.word,
            'turning_round': self.turning_round,
            'distance_left_m': f'{state.distance_left_m:.1f}' if state else '',
            'progress_m': f'{state.progress_m:.1f}' if state else '',
            'route_length_m': f'{self.route.length_m:.1f}' if self.route else '',
            'off_route_count': self.tracker.off_route_count if self.tracker else 0,
            'exit_crossed': self.last_crossed or '',
            'replans': self.replans,
            'goal': f'{self.goal.layer}:{self.goal.x:.2f},{self.goal.y:.2f}' if self.goal else '',
        }

