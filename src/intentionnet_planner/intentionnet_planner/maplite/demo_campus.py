"""Draws the shipped demo site maps/demo_campus: its own OSM extract and floor plans (regenerate with
`intentionnet map make-demo --out maps/demo_campus`).

The campus frame is east/north metres from an anchor near Northwestern University (Evanston, IL), axis
aligned with UTM zone 16N, so floor plans need no rotation. Building A (Lab, two floors joined by two
stairs) and building B (Library, one floor) are joined by a linkway and both open onto footpaths.
"""

from __future__ import annotations

import itertools
import os
import shutil
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import yaml

from intentionnet_planner.maplite.gps_layer import UtmProjection
from intentionnet_planner.maplite.occupancy import write_map_yaml

ANCHOR_LATLON = (42.0560, -87.6790)
RESOLUTION = 0.1
LIBRARY_OFFSET_X = 70.0  # the library map's x = 0 lies at campus x = 70 (the middle of the linkway)
WALL = 0.3

# (tags, polyline in campus metres); vertices that coincide are one OSM node, so junctions are shared
WAYS: list[tuple[dict[str, str], list[tuple[float, float]]]] = [
    ({'highway': 'footway', 'name': 'South Walk'},
     [(-200, -30), (-150, -30), (29.25, -30), (105, -30), (160, -30), (300, -30), (450, -30)]),
    ({'highway': 'footway', 'name': 'North Walk'},
     [(-200, 70), (-150, 70), (29.25, 70), (160, 70), (300, 70), (450, 70)]),
    ({'highway': 'pedestrian', 'name': 'Deering Walk'}, [(-200, 200), (-150, 200), (160, 200), (300, 200), (450, 200)]),
    ({'highway': 'footway'}, [(-150, -120), (-150, -30), (-150, 70), (-150, 200)]),
    ({'highway': 'footway', 'footway': 'sidewalk'}, [(160, -30), (160, 19.5), (160, 70), (160, 200)]),
    ({'highway': 'path'}, [(300, -120), (300, -30), (300, 70), (300, 120)]),
    ({'highway': 'steps', 'step_count': '12'}, [(300, 120), (300, 130)]),
    ({'highway': 'footway'}, [(300, 130), (300, 200)]),
    ({'highway': 'footway'}, [(450, -120), (450, -30), (450, 70), (450, 200)]),
    ({'highway': 'footway', 'name': 'Lab south path'}, [(29.25, -0.5), (29.25, -30)]),
    ({'highway': 'footway', 'name': 'Lab north path'}, [(29.25, 40.5), (29.25, 70)]),
    ({'highway': 'footway', 'name': 'Library south path'}, [(105, -0.5), (105, -30)]),
    ({'highway': 'footway', 'name': 'Library east path'}, [(130.5, 19.5), (160, 19.5)]),
    ({'highway': 'footway', 'name': 'Diagonal'}, [(160, 70), (300, 200)]),
    ({'highway': 'residential', 'name': 'Sheridan Road'},
     [(-200, -150), (-200, -120), (-200, -30), (-200, 70), (-200, 200), (-200, 250)]),
    ({'highway': 'service', 'name': 'Service Drive'}, [(-200, -120), (-150, -120), (300, -120), (450, -120)]),
    # not walkable: the filter must drop these
    ({'highway': 'trunk', 'name': 'Lake Shore Drive'}, [(520, -150), (520, 250)]),
    ({'highway': 'trunk_link'}, [(450, 200), (520, 200)]),
    ({'highway': 'service', 'foot': 'no', 'name': 'Loading Dock'}, [(450, -120), (520, -120)]),
    ({'highway': 'service', 'access': 'private', 'name': 'Staff Lane'}, [(-200, 250), (-100, 250)]),
    ({'railway': 'rail', 'name': 'Metra'}, [(-250, -150), (-250, 250)]),
    ({'landuse': 'grass'}, [(180, 90), (280, 90), (280, 180), (180, 180), (180, 90)]),
    ({'highway': 'pedestrian', 'area': 'yes', 'name': 'Plaza'},
     [(170, -25), (200, -25), (200, 10), (170, 10), (170, -25)]),
]
BUILDINGS: list[tuple[str, tuple[float, float, float, float]]] = [
    ('Lab', (0, 0, 60, 40)),
    ('Library', (80, 0, 130, 40)),
    ('Linkway', (60, 17.7, 80, 21.3)),
    ('Hall C', (175, 135, 225, 185)),   # north of the Diagonal, which passes its south-east corner 4.6 m off
    ('Gym D', (320, -100, 400, -50)),
    ('Dorm E', (-120, 100, -60, 180)),
]


def campus_latlon(x: float, y: float) -> tuple[float, float]:
    """(lat, lon) of a point in the campus frame."""
    projection = UtmProjection.for_point(*ANCHOR_LATLON)
    east, north = projection.to_utm(*ANCHOR_LATLON)
    return projection.to_latlon(east + x, north + y)


def osm_xml() -> str:
    """The campus as OpenStreetMap XML (ways with shared junction nodes, buildings as closed ways)."""
    node_ids: dict[tuple[float, float], int] = {}
    ways: list[str] = []

    def node(point: tuple[float, float]) -> int:
        return node_ids.setdefault((round(point[0], 2), round(point[1], 2)), len(node_ids) + 1)

    rings = [({'building': 'yes', 'name': name}, [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)])
             for name, (x0, y0, x1, y1) in BUILDINGS]
    for way_id, (tags, points) in enumerate(WAYS + rings, start=1):
        refs = ''.join(f'<nd ref="{node(p)}"/>' for p in points)
        tag_xml = ''.join(f'<tag k={quoteattr(k)} v={quoteattr(v)}/>' for k, v in tags.items())
        ways.append(f'  <way id="{way_id}" version="1">{refs}{tag_xml}</way>')
    nodes = []
    for (x, y), ident in node_ids.items():
        lat, lon = campus_latlon(x, y)
        nodes.append(f'  <node id="{ident}" version="1" lat="{lat:.8f}" lon="{lon:.8f}"/>')
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6" generator="intentionnet make-demo">\n'
            + '\n'.join(nodes + ways) + '\n</osm>\n')


class FloorPlan:
    """A drawing board in metres (row 0 at the bottom); everything starts occupied, outside the building unknown."""

    def __init__(self, width_m: float, height_m: float, *outline: tuple[float, float, float, float]) -> None:
        shape = (round(height_m / RESOLUTION), round(width_m / RESOLUTION))
        self.free = np.zeros(shape, bool)
        self.inside = np.zeros(shape, bool)
        for rectangle in outline:
            self._cells(self.inside, *rectangle)[...] = True

    @staticmethod
    def _cells(array: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
        c0, c1 = round(x0 / RESOLUTION), round(x1 / RESOLUTION)
        r0, r1 = round(y0 / RESOLUTION), round(y1 / RESOLUTION)
        return array[max(r0, 0):max(r1, 0), max(c0, 0):max(c1, 0)]

    def paint(self, x0: float, y0: float, x1: float, y1: float, free: bool) -> None:
        """Set a rectangle free (a space) or occupied (a wall, a desk)."""
        self._cells(self.free, x0, y0, x1, y1)[...] = free

    @property
    def unknown(self) -> np.ndarray:
        """What the plan does not show: outside the building and its linkway."""
        return ~self.inside & ~self.free

    def room_row(self, xs: list[float], y0: float, y1: float, door_y: float) -> None:
        """Rooms between x dividers, each with a 1.2 m doorway onto the corridor wall at door_y and a desk."""
        for left, right in itertools.pairwise(xs):
            self.paint(right - 0.1, y0, right + 0.1, y1, free=False)
            middle = (left + right) / 2
            self.paint(middle - 0.6, door_y - WALL, middle + 0.6, door_y + WALL, free=True)
            depth = (y1 - y0) / 2
            self.paint(middle - 1.5, (y0 + y1) / 2 - depth / 6, middle + 1.5, (y0 + y1) / 2 + depth / 6, free=False)


def _lab_floor(ground: bool) -> FloorPlan:
    """Building A: E-W corridor y 18-21, N-S corridor x 28-30.5, rooms; ground floor has doors and the linkway."""
    linkway = [(60, 17.7, 70, 21.3)] if ground else []
    plan = FloorPlan(70.0 if ground else 60.0, 40.0, (0, 0, 60, 40), *linkway)
    plan.paint(WALL, WALL, 60 - WALL, 40 - WALL, free=True)
    plan.paint(WALL, 18 - WALL, 60 - WALL, 18, free=False)   # corridor walls
    plan.paint(WALL, 21, 60 - WALL, 21 + WALL, free=False)
    plan.paint(28 - WALL, WALL, 28, 40 - WALL, free=False)
    plan.paint(30.5, WALL, 30.5 + WALL, 40 - WALL, free=False)
    plan.paint(28, 18 - WALL, 30.5, 21 + WALL, free=True)    # the crossing
    plan.paint(28 - WALL, 18, 30.5 + WALL, 21, free=True)
    plan.room_row([WALL, 10, 19, 28 - WALL], WALL, 18 - WALL, door_y=18 - WALL / 2)
    plan.room_row([30.5 + WALL, 40, 50, 60 - WALL], WALL, 18 - WALL, door_y=18 - WALL / 2)
    plan.room_row([30.5 + WALL, 45, 60 - WALL], 21 + WALL, 40 - WALL, door_y=21 + WALL / 2)
    if ground:
        plan.room_row([WALL, 14, 28 - WALL], 21 + WALL, 40 - WALL, door_y=21 + WALL / 2)
        plan.paint(28, 0, 30.5, WALL, free=True)             # south door
        plan.paint(28, 40 - WALL, 30.5, 40, free=True)       # north door
        plan.paint(60 - WALL, 18, 70, 21, free=True)         # linkway to the library
    else:  # upper floor: open-plan lab with desk rows
        plan.paint(WALL, 21 + WALL, 28 - WALL, 40 - WALL, free=True)
        plan.paint(13, 21 - 0.01, 15, 21 + WALL, free=True)
        for x in (4, 10, 16, 22):
            plan.paint(x, 25, x + 3, 36, free=False)
    return plan


def _library_floor() -> FloorPlan:
    """Building B (local x 10-60 = campus 80-130): reading hall with shelves, linkway from the west."""
    plan = FloorPlan(60.0, 40.0, (10, 0, 60, 40), (0, 17.7, 10, 21.3))
    plan.paint(10 + WALL, WALL, 60 - WALL, 40 - WALL, free=True)
    plan.paint(0, 18, 10 + WALL, 21, free=True)              # linkway half
    for x in range(16, 56, 5):                                 # shelves north and south of the main aisle
        plan.paint(x, 4, x + 1.2, 15, free=False)
        plan.paint(x, 25, x + 1.2, 36, free=False)
    plan.paint(34, 0, 36.5, WALL, free=True)                 # south door
    plan.paint(60 - WALL, 18, 60, 21, free=True)             # east door
    return plan


def manifest() -> dict:
    """site.yaml of the demo campus."""
    def gps(x: float, y: float) -> list[float]:
        return [round(v, 8) for v in campus_latlon(x, y)]

    def exit_(ident: str, kind: str, map_id: str, x: float, y: float, campus_x: float = 0.0) -> dict:
        entry = {'id': ident, 'type': kind, 'map': map_id, 'position': [x, y]}
        if kind == 'outdoors':
            entry['gps'] = gps(x + campus_x, y)
        return entry

    return {
        'name': 'demo_campus',
        'description': 'Project-authored demo campus near Northwestern University: Lab (2 floors), Library, linkway.',
        'gps_layer': {'osm': 'campus.osm'},
        'local_maps': [
            {'id': 'lab_l1', 'map': 'floorplans/lab_l1.yaml', 'building': 'Lab', 'floor': 1},
            {'id': 'lab_l2', 'map': 'floorplans/lab_l2.yaml', 'building': 'Lab', 'floor': 2},
            {'id': 'lib_l1', 'map': 'floorplans/lib_l1.yaml', 'building': 'Library', 'floor': 1},
        ],
        'exits': [
            exit_('lab_l1_stairs_w', 'stairs', 'lab_l1', 5.0, 19.5),
            exit_('lab_l1_stairs_e', 'stairs', 'lab_l1', 55.0, 19.5),
            exit_('lab_l1_linkway', 'linkway', 'lab_l1', 69.7, 19.5),
            exit_('lab_south_door', 'outdoors', 'lab_l1', 29.25, 1.0),
            exit_('lab_north_door', 'outdoors', 'lab_l1', 29.25, 39.0),
            exit_('lab_l2_stairs_w', 'stairs', 'lab_l2', 5.0, 19.5),
            exit_('lab_l2_stairs_e', 'stairs', 'lab_l2', 55.0, 19.5),
            exit_('lib_linkway', 'linkway', 'lib_l1', 0.3, 19.5),
            exit_('lib_south_door', 'outdoors', 'lib_l1', 35.25, 1.0, LIBRARY_OFFSET_X),
            exit_('lib_east_door', 'outdoors', 'lib_l1', 59.5, 19.5, LIBRARY_OFFSET_X),
        ],
        'connections': [
            ['lab_l1_stairs_w', 'lab_l2_stairs_w'],
            ['lab_l1_stairs_e', 'lab_l2_stairs_e'],
            ['lab_l1_linkway', 'lib_linkway'],
        ],
    }


def make_demo(out: str | Path) -> Path:
    """Write the whole bundle to a temporary folder, then swap it in (a failure leaves the old one)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f'.{out.name}-'))
    staging.chmod(0o755)
    try:
        (staging / 'campus.osm').write_text(osm_xml())
        for name, plan in (('lab_l1', _lab_floor(True)), ('lab_l2', _lab_floor(False)), ('lib_l1', _library_floor())):
            write_map_yaml(staging / 'floorplans', name, plan.free, RESOLUTION, unknown=plan.unknown)
        header = '# Demo site drawn by intentionnet_planner/maplite/demo_campus.py: do not edit, regenerate.\n'
        (staging / 'site.yaml').write_text(header + yaml.safe_dump(manifest(), sort_keys=False, width=120))
        if out.exists():
            retired = Path(tempfile.mkdtemp(dir=out.parent, prefix=f'.{out.name}-old-'))
            os.replace(out, retired / out.name)
            os.replace(staging, out)
            shutil.rmtree(retired)
        else:
            os.replace(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out
