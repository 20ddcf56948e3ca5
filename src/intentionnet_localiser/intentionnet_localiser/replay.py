"""Recorded odometry and fixes through the localiser in stamp order, and what came out of it."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

from intentionnet_common.geometry import Pose2D
from intentionnet_localiser.gps import GpsFix
from intentionnet_localiser.localiser import Localiser


@dataclass(frozen=True)
class TrackPoint:
    """The localiser's output after one odometry message."""

    stamp: float
    layer: str
    mode: str
    pose: Pose2D


def replay(localiser: Localiser, odometry: Sequence[tuple[float, Pose2D]],
           fixes: Sequence[GpsFix] = ()) -> list[TrackPoint]:
    """Feed both streams merged by stamp (a fix before odometry of the same stamp), as the node would see them."""
    events = sorted([(fix.stamp, 0, fix) for fix in fixes] + [(stamp, 1, pose) for stamp, pose in odometry],
                    key=lambda event: event[:2])
    track = []
    for stamp, kind, item in events:
        if kind == 0:
            localiser.update_gps(item)
        elif localiser.update_odometry(stamp, item) and localiser.pose is not None:
            track.append(TrackPoint(stamp, localiser.layer, localiser.mode, localiser.pose))
    return track


def track_length(poses: Sequence[Pose2D]) -> float:
    """Sum of the planar steps between consecutive poses."""
    return sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(poses))


def summarise(track: Sequence[TrackPoint], localiser: Localiser) -> dict:
    """Figures of a replay, for people and for --json: distance per mode, layers, the end pose, the counters."""
    by_mode: dict[str, float] = {}
    for a, b in itertools.pairwise(track):
        if a.layer == b.layer:
            by_mode[b.mode] = by_mode.get(b.mode, 0.0) + math.hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y)
    end = track[-1] if track else None
    return {
        'poses': len(track),
        'duration_s': track[-1].stamp - track[0].stamp if track else 0.0,
        'distance_m': sum(by_mode.values()),
        'distance_by_mode_m': by_mode,
        'layers': list(dict.fromkeys(point.layer for point in track)),
        'end': None if end is None else {'layer': end.layer, 'mode': end.mode, **asdict(end.pose)},
        'position_std_m': localiser.position_std_m,
        'last_fix_quality': localiser.last_fix_quality,
        'counters': asdict(localiser.counters),
    }
