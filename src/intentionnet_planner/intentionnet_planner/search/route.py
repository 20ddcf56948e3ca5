"""A planned route: metric segments per layer, joined into legs that carry the DLM intentions."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_planner.intentions.dlm import (
    FORWARD,
    STOP,
    Intention,
    clipped_radius,
    leg_intentions,
    rdp,
    trim_ends,
    turn_angles,
    word_for_angle,
)
from intentionnet_planner.intentions.polyline import arc_lengths, drop_repeated, project
from intentionnet_planner.search.config import PlannerConfig

METRIC_KINDS = ('intra', 'gps')  # segments walked on one layer
TRANSITION_KINDS = ('inter_map', 'inter_layer')  # Exit-to-Exit jumps between layers: no length, no intentions
JUNCTION_MATCH_M = 3.0  # a door or linkway whose two sides lie this close in UTM is walked straight through


@dataclass
class RouteSegment:
    """One edge of the route as a polyline (N x 2 metres in `layer`); a transition holds the arrival point only."""

    layer: str
    kind: str
    polyline: np.ndarray
    from_exit: str | None = None
    to_exit: str | None = None

    @property
    def length_m(self) -> float:
        """Walked length (0 for transitions)."""
        return float(arc_lengths(self.polyline)[-1]) if self.kind in METRIC_KINDS and len(self.polyline) else 0.0

    def to_json(self) -> dict:
        """Plain types for JSON output."""
        return {'layer': self.layer, 'kind': self.kind, 'from_exit': self.from_exit, 'to_exit': self.to_exit,
                'length_m': round(self.length_m, 3), 'polyline': np.round(self.polyline, 3).tolist()}


@dataclass
class Leg:
    """Consecutive metric segments on one layer: the stretch the tracker follows between two Exit crossings."""

    layer: str
    path: np.ndarray            # full-resolution polyline (drawn in the LPE and on plan/path)
    control: np.ndarray         # RDP control points (tracked, and where intentions sit)
    s_start: float              # route arc length where the leg begins
    entry_exit: str | None      # the Exit (on this leg's layer) through which the leg is entered
    segment_indices: list[int]
    segment_ends: np.ndarray    # the last point of each of those segments
    intentions: list[Intention] = field(default_factory=list)
    control_s: np.ndarray = field(init=False, repr=False)       # arc length at each control point
    segment_ends_s: np.ndarray = field(init=False, repr=False)  # leg arc length where each segment ends
    length_m: float = field(init=False)

    def __post_init__(self) -> None:
        self.control_s = arc_lengths(self.control)
        self.length_m = float(self.control_s[-1]) if len(self.control) else 0.0
        self.segment_ends_s = np.array([project(self.control, self.control_s, end)[0] for end in self.segment_ends])

    def segment_at(self, s_leg: float) -> int:
        """Index (into Route.segments) of the segment holding leg arc length s_leg."""
        position = int(np.searchsorted(self.segment_ends_s, s_leg - 1e-9))
        return self.segment_indices[min(position, len(self.segment_indices) - 1)]

    @property
    def s_end(self) -> float:
        """Route arc length where the leg ends."""
        return self.s_start + self.length_m


@dataclass
class Route:
    """What plan_route returns: segments, the legs built from them, intentions and total length."""

    segments: list[RouteSegment]
    legs: list[Leg]
    intentions: list[Intention]
    goal_layer: str
    goal_xy: tuple[float, float]

    @property
    def length_m(self) -> float:
        """Length along the tracked (simplified) legs."""
        return self.legs[-1].s_end if self.legs else 0.0

    @property
    def layers(self) -> list[str]:
        """The layers in the order they are walked."""
        return [leg.layer for leg in self.legs]

    @property
    def exits(self) -> list[str]:
        """Every Exit on the route, in order."""
        names: list[str] = []
        for segment in self.segments:
            for name in (segment.from_exit, segment.to_exit):
                if name is not None and (not names or names[-1] != name):
                    names.append(name)
        return names

    def to_json(self) -> dict:
        """The route as plain JSON types: length, layers, Exits, polylines, intentions."""
        return {'length_m': round(self.length_m, 3), 'layers': self.layers, 'exits': self.exits,
                'goal': {'layer': self.goal_layer, 'x': round(self.goal_xy[0], 3), 'y': round(self.goal_xy[1], 3)},
                'segments': [segment.to_json() for segment in self.segments],
                'intentions': [intention.to_json() for intention in self.intentions]}


def assemble_route(segments: list[RouteSegment], config: PlannerConfig) -> Route:
    """Join metric segments per layer into legs, simplify them and read the intentions off them."""
    if not segments or segments[0].kind not in METRIC_KINDS:
        raise ValueError('a route starts with a metric segment')
    legs: list[Leg] = []
    entry_exit: str | None = None
    pending: list[int] = []
    s_start = 0.0

    def close_leg() -> None:
        nonlocal s_start
        path = drop_repeated(np.concatenate([segments[i].polyline for i in pending]))
        control = trim_ends(rdp(path, config.rdp_tolerance_m), config.end_trim_m) if len(path) > 1 else np.repeat(
            path, 2, axis=0)
        ends = np.array([segments[i].polyline[-1] for i in pending])
        leg = Leg(segments[pending[0]].layer, path, control, s_start, entry_exit, list(pending), ends)
        leg.intentions = leg_intentions(leg.layer, control, s_start, config.turn_threshold_rad,
                                        config.influence_radius_range, config.turn_merge_m)
        legs.append(leg)
        s_start = leg.s_end
        pending.clear()

    for index, segment in enumerate(segments):
        if segment.kind in TRANSITION_KINDS:
            if pending:
                close_leg()
            entry_exit = segment.to_exit
            continue
        if pending and segments[pending[-1]].layer != segment.layer:
            raise ValueError(f'segment {index} changes layer without a transition')
        pending.append(index)
    if not pending:
        raise ValueError('a route ends with a metric segment')
    close_leg()
    goal = legs[-1].control[-1]
    stop = Intention(legs[-1].layer, (float(goal[0]), float(goal[1])), STOP, config.goal_radius_m, legs[-1].s_end)
    legs[-1].intentions.append(stop)
    intentions = [intention for leg in legs for intention in leg.intentions]
    return Route(segments, legs, intentions, legs[-1].layer, stop.position)


def add_junction_turns(route: Route, frames: dict[str, Pose2D], junctions: list[int], config: PlannerConfig) -> None:
    """Turns where a leg meets the next one at a door or linkway (leg indices of the arrivals in `junctions`).

    The inter-layer edge itself makes no intention (paper 5.2), but walking out of a door onto a path that
    runs sideways is a turn: both legs are put in UTM (`frames`: each layer's placement) and the angle
    between the last segment in and the first segment out is thresholded like any other.
    """
    for index in junctions:
        before, after = route.legs[index - 1], route.legs[index]
        if before.layer not in frames or after.layer not in frames or len(before.control) < 2 \
                or len(after.control) < 2:
            continue
        incoming = _placed(frames[before.layer], before.control[-2:])
        outgoing = _placed(frames[after.layer], after.control[:2])
        if math.dist(incoming[-1], outgoing[0]) > JUNCTION_MATCH_M:
            continue
        angle = float(turn_angles(np.vstack([incoming, outgoing[1:]]))[0])
        word = word_for_angle(angle, config.turn_threshold_rad)
        if word == FORWARD:
            continue
        nearest_midpoint = min(np.hypot(*np.diff(incoming, axis=0)[0]), np.hypot(*np.diff(outgoing, axis=0)[0])) / 2
        position = (float(after.control[0, 0]), float(after.control[0, 1]))
        radius = clipped_radius(nearest_midpoint, config.influence_radius_range)
        turn = Intention(after.layer, position, word, radius, after.s_start)
        after.intentions.insert(0, turn)
    route.intentions = sorted((i for leg in route.legs for i in leg.intentions), key=lambda i: i.s)


def _placed(frame: Pose2D, points: np.ndarray) -> np.ndarray:
    """Points of a layer in UTM."""
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    x, y = points[:, 0], points[:, 1]
    return np.column_stack([frame.x + c * x - s * y, frame.y + s * x + c * y])
