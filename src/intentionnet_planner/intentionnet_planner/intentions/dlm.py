"""DLM intentions (paper 5.2, figure 6): RDP-simplified paths, turn angles thresholded into words."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from intentionnet_planner.intentions.polyline import arc_lengths, drop_repeated, point_at

LEFT, FORWARD, RIGHT, STOP = 'left', 'forward', 'right', 'stop'
WORDS = (LEFT, FORWARD, RIGHT, STOP)


@dataclass(frozen=True)
class Intention:
    """A DLM word that holds within `radius` metres of its control point (`s`: route arc length there)."""

    layer: str
    position: tuple[float, float]
    word: str
    radius: float
    s: float

    def to_json(self) -> dict:
        """Plain types for JSON output."""
        return {'layer': self.layer, 'x': round(self.position[0], 3), 'y': round(self.position[1], 3),
                'word': self.word, 'radius_m': round(self.radius, 3), 's_m': round(self.s, 3)}


def rdp(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Ramer-Douglas-Peucker simplification (GEOS): endpoints kept, no dropped point farther than tolerance."""
    import shapely

    points = np.asarray(points, dtype=float)
    if len(points) < 3:
        return points.copy()
    line = shapely.LineString(points)
    return shapely.get_coordinates(shapely.simplify(line, tolerance, preserve_topology=False))


def trim_ends(control: np.ndarray, trim: float) -> np.ndarray:
    """Drop interior control points within `trim` metres of a leg's ends (a doorway or goal a step aside)."""
    if len(control) < 3 or trim <= 0:
        return control
    s_at = arc_lengths(control)
    keep = (s_at > trim) & (s_at < s_at[-1] - trim)
    keep[[0, -1]] = True
    return control[keep]


def turn_angles(points: np.ndarray) -> np.ndarray:
    """Signed heading change at each interior vertex (counter-clockwise, i.e. left, positive), radians."""
    steps = np.diff(points, axis=0)
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    return (np.diff(headings) + math.pi) % (2.0 * math.pi) - math.pi


def word_for_angle(angle: float, threshold: float) -> str:
    """left / right beyond the threshold, forward within it."""
    if angle > threshold:
        return LEFT
    if angle < -threshold:
        return RIGHT
    return FORWARD


def turn_groups(s_at: np.ndarray, span: float) -> list[list[int]]:
    """Interior vertices grouped greedily so that each group spans at most `span` metres of route.

    A* hugs inner corners, so one corridor corner can come out of RDP as two 45-degree bends a
    metre or two apart: they are one turn. A jog (left then right) in a group sums to forward.
    """
    groups: list[list[int]] = []
    for index in range(1, len(s_at) - 1):
        if groups and s_at[index] - s_at[groups[-1][0]] <= span:
            groups[-1].append(index)
        else:
            groups.append([index])
    return groups


def clipped_radius(nearest_midpoint: float, radius_range: tuple[float, float]) -> float:
    """A turn's influence radius: its distance to the nearest midpoint, clipped to (min, max).

    Figure 6: the radius is the smaller of 5 m and that distance, so a turn is announced close to it and
    the next turn's region never overlaps it.
    """
    return float(np.clip(nearest_midpoint, *radius_range))


def influence_radius(control: np.ndarray, position: np.ndarray, group: list[int],
                     radius_range: tuple[float, float]) -> float:
    """The clipped distance to the nearest midpoint of a segment outside the turn."""
    outside = [i for i in range(len(control) - 1) if not (i + 1 in group and i in group)]
    midpoints = (control[outside] + control[[i + 1 for i in outside]]) / 2.0
    return clipped_radius(np.hypot(*(midpoints - position).T).min(), radius_range)


def leg_intentions(layer: str, control: np.ndarray, s_start: float, turn_threshold: float,
                   radius_range: tuple[float, float], merge_span: float = 0.0) -> list[Intention]:
    """The left/right intentions of one simplified polyline; forward holds everywhere else."""
    control = drop_repeated(control)
    if len(control) < 3:
        return []
    angles = turn_angles(control)
    s_at = arc_lengths(control)
    intentions = []
    for group in turn_groups(s_at, merge_span):
        word = word_for_angle(float(sum(angles[i - 1] for i in group)), turn_threshold)
        if word == FORWARD:
            continue
        s = float(np.mean(s_at[group]))
        position = point_at(control, s_at, s)
        radius = influence_radius(control, position, group, radius_range)
        intentions.append(Intention(layer, (float(position[0]), float(position[1])), word, radius, s_start + s))
    return intentions
