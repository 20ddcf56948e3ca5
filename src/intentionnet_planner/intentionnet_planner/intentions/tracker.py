"""The runtime intention tracker: monotone progress along the route, the word to issue, Exit crossings, off route."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from intentionnet_planner.intentions.dlm import FORWARD, LEFT, RIGHT, STOP, Intention
from intentionnet_planner.intentions.polyline import heading_at, point_at, project
from intentionnet_planner.search.config import UTM, PlannerConfig

if TYPE_CHECKING:
    from intentionnet_planner.search.route import Leg, Route

# Progress may slide back this far, so a pose a little behind the last progress still projects on the route.
_BACK_WINDOW_M = 1.0


@dataclass(frozen=True)
class TrackerState:
    """What the tracker says after one pose: the word, where along the route, and what happened."""

    word: str
    progress_m: float
    distance_left_m: float
    segment_index: int
    layer: str
    crossed_exit: str | None
    off_route: bool
    distance_to_route_m: float
    intention: Intention | None
    turning_round: bool = False   # the word is left / right because the robot faces away from the route


class IntentionTracker:
    """Follows one route pose by pose; progress never goes back and is searched in a window ahead."""

    def __init__(self, route: Route, config: PlannerConfig):
        self.route = route
        self.config = config
        self.leg_index = 0
        self.s_leg = 0.0
        self.off_route_count = 0
        self._distance = 0.0
        self._turn_round_word: str | None = None

    @property
    def leg(self) -> Leg:
        """The leg being walked."""
        return self.route.legs[self.leg_index]

    @property
    def progress_m(self) -> float:
        """Route arc length reached so far."""
        return self.leg.s_start + self.s_leg

    @property
    def finished(self) -> bool:
        """Whether the goal is reached."""
        return self.route.length_m - self.progress_m <= self.config.goal_radius_m

    def update(self, layer: str, x: float, y: float, yaw: float | None = None) -> TrackerState:
        """Take one localised pose (layer = map id or utm; yaw None: heading unknown) and say what to do now."""
        crossed = None
        if layer != self.leg.layer:
            crossed = self._enter_next_leg_on(layer)
        if layer == self.leg.layer:
            self._advance(x, y)
            if self._exit_reached():
                self.leg_index += 1
                self.s_leg = 0.0
                crossed = self.leg.entry_exit
        elif not self._previous_layer(layer):
            self.off_route_count += 1  # a layer the route does not go through now
        self._turn_round_word = self._turn_round(layer, x, y, yaw)
        return self._state(crossed)

    def relocate(self, x: float, y: float, yaw: float, step_m: float = 0.1) -> None:
        """The robot was carried to (x, y) facing yaw (an operator stepped in): progress goes to where the current
        leg passes nearest while running that way, behind the old progress as well as ahead, so a route that runs
        into a dead end and out again is taken up on the pass the robot was put on."""
        leg = self.leg
        s_at = np.append(np.arange(0.0, leg.length_m, step_m), leg.length_m)
        points = np.stack([np.interp(s_at, leg.control_s, leg.control[:, i]) for i in (0, 1)], axis=1)
        distance = np.hypot(points[:, 0] - x, points[:, 1] - y)
        segment = np.clip(np.searchsorted(leg.control_s, s_at, side='right') - 1, 0, len(leg.control) - 2)
        direction = leg.control[segment + 1] - leg.control[segment]
        along = direction @ np.array([math.cos(yaw), math.sin(yaw)]) > 0.0
        self.s_leg = float(s_at[np.argmin(np.where(along, distance, np.inf)) if along.any() else np.argmin(distance)])
        self.off_route_count = 0
        self._turn_round_word = None

    def exit_heading(self) -> float:
        """Direction of travel where the current leg begins (the heading out of the Exit just crossed)."""
        return heading_at(self.leg.control, self.leg.control_s, 0.0)

    def _enter_next_leg_on(self, layer: str) -> str | None:
        """The localiser switched layer on its own: jump to the next leg if it lies on that layer."""
        following = self.leg_index + 1
        if following < len(self.route.legs) and self.route.legs[following].layer == layer:
            self.leg_index, self.s_leg = following, 0.0
            return self.leg.entry_exit
        return None

    def _previous_layer(self, layer: str) -> bool:
        """Poses still on the layer just left (the localiser has not re-anchored yet) are ignored."""
        return self.leg_index > 0 and self.route.legs[self.leg_index - 1].layer == layer

    def _advance(self, x: float, y: float) -> None:
        """Project into the window ahead; move progress forward only, count poses too far from the route."""
        leg = self.leg
        s, distance = project(leg.control, leg.control_s, (x, y), self.s_leg - _BACK_WINDOW_M,
                              self.s_leg + self.config.progress_window_m)
        self._distance = distance
        limit = self.config.off_route_distance_gps_m if leg.layer == UTM else self.config.off_route_distance_m
        if distance > limit:
            self.off_route_count += 1
            return
        self.off_route_count = 0
        self.s_leg = max(self.s_leg, s)

    def _turn_round(self, layer: str, x: float, y: float, yaw: float | None) -> str | None:
        """left / right towards the route while the robot faces away from it, as an operator would press them.

        After a missed turn the way back (or a replanned route) starts behind the robot, where no DLM word points;
        told forward it would walk on. The turn starts beyond turn_round_deg and holds until the route lies within
        turn_round_done_deg of the heading.
        """
        if yaw is None or layer != self.leg.layer or self.finished:
            return None
        leg = self.leg
        ahead_x, ahead_y = point_at(leg.control, leg.control_s, self.s_leg + self.config.turn_round_lookahead_m)
        if math.hypot(ahead_x - x, ahead_y - y) < 1e-6:
            return self._turn_round_word
        off = math.remainder(math.atan2(ahead_y - y, ahead_x - x) - yaw, math.tau)
        if self._turn_round_word:   # keep the side chosen, so a route right behind cannot make it dither
            return self._turn_round_word if abs(off) > math.radians(self.config.turn_round_done_deg) else None
        if abs(off) <= math.radians(self.config.turn_round_deg):
            return None
        return LEFT if off > 0 else RIGHT

    def _exit_reached(self) -> bool:
        """The leg's closing Exit is passed when progress is within exit_reach_m of it."""
        return (self.leg_index + 1 < len(self.route.legs)
                and self.s_leg >= self.leg.length_m - self.config.exit_reach_m)

    def _active_intention(self) -> Intention | None:
        """The intention whose influence (begun turn_lookahead_m early) holds, nearest first.

        Arc length runs on across Exits, so a turn just behind a doorway is issued before it is reached.
        """
        s = self.progress_m
        lookahead = self.config.turn_lookahead_m
        active = [i for i in self.route.intentions
                  if i.word != STOP and i.s - i.radius - lookahead <= s <= i.s + i.radius]
        return min(active, key=lambda i: abs(i.s - s)) if active else None

    def _state(self, crossed: str | None) -> TrackerState:
        """Assemble the answer for the current progress."""
        intention = self.route.intentions[-1] if self.finished else self._active_intention()
        word = self._turn_round_word or (intention.word if intention else FORWARD)
        return TrackerState(
            word=word,
            progress_m=self.progress_m,
            distance_left_m=max(self.route.length_m - self.progress_m, 0.0),
            segment_index=self.leg.segment_at(self.s_leg),
            layer=self.leg.layer,
            crossed_exit=crossed,
            off_route=self.off_route_count >= self.config.off_route_updates,
            distance_to_route_m=self._distance,
            intention=intention,
            turning_round=self._turn_round_word is not None,
        )
