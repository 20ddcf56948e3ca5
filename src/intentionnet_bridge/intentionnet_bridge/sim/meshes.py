"""Geometry for the MuJoCo world: wall faces extruded from an occupancy grid, prisms from footprints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely


@dataclass(frozen=True)
class MeshData:
    """Vertices (N x 3), triangles (M x 3) and texture coordinates (N x 2) of one mesh."""

    vertices: np.ndarray
    faces: np.ndarray
    texcoords: np.ndarray

    @property
    def empty(self) -> bool:
        """True when there is nothing to draw."""
        return len(self.faces) == 0


def wall_segments(blocked: np.ndarray, resolution: float, origin: tuple[float, float],
                  tolerance_m: float) -> np.ndarray:
    """Wall faces along the blocked/free boundary as directed segments (K x 4: x0, y0, x1, y1).

    The boundary is traced with marching squares and simplified (Douglas-Peucker, `tolerance_m`), so jagged
    and diagonal walls become a few long faces: rendering cost grows with vertices. Row 0 of `blocked` is at
    the bottom; outside the grid counts as blocked. Each segment runs with the free side on its left.
    """
    from skimage.measure import approximate_polygon, find_contours

    padded = np.pad(blocked, 1, constant_values=True)
    tolerance_cells = max(tolerance_m / resolution, 0.5)
    pieces = []
    for contour in find_contours(padded.astype(np.float32), 0.5):
        if _free_on_right(_to_segments(contour, resolution, origin), padded, resolution, origin):
            contour = contour[::-1]  # decided on the exact outline, before simplifying moves it
        segments = _to_segments(approximate_polygon(contour, tolerance_cells), resolution, origin)
        pieces.append(segments[np.any(segments[:, :2] != segments[:, 2:], axis=1)])
    return np.concatenate(pieces) if pieces else np.zeros((0, 4))


def _to_segments(contour: np.ndarray, resolution: float, origin: tuple[float, float]) -> np.ndarray:
    """Consecutive (row, col) points of the padded grid as world segments (K x 4)."""
    xy = np.column_stack([origin[0] + (contour[:, 1] - 0.5) * resolution,
                          origin[1] + (contour[:, 0] - 0.5) * resolution])
    return np.column_stack([xy[:-1], xy[1:]])


def _free_on_right(segments: np.ndarray, padded: np.ndarray, resolution: float, origin: tuple[float, float]) -> bool:
    """Whether most probes just left of the segments' midpoints are blocked (the contour runs the wrong way)."""
    direction = segments[:, 2:] - segments[:, :2]
    left = np.column_stack([-direction[:, 1], direction[:, 0]]) / np.linalg.norm(direction, axis=1)[:, None]
    probes = (segments[:, :2] + segments[:, 2:]) / 2 + 0.25 * resolution * left
    cols = np.clip(np.floor((probes[:, 0] - origin[0]) / resolution).astype(int) + 1, 0, padded.shape[1] - 1)
    rows = np.clip(np.floor((probes[:, 1] - origin[1]) / resolution).astype(int) + 1, 0, padded.shape[0] - 1)
    return padded[rows, cols].mean() > 0.5


def extrude_segments(segments: np.ndarray, height: float, z0: float, texture_metres: float) -> MeshData:
    """Vertical quads over directed segments (free side on the left), UVs in texture repeats."""
    count = len(segments)
    p0, p1 = segments[:, :2], segments[:, 2:]
    length = np.linalg.norm(p1 - p0, axis=1)
    bottom, top = np.full(count, z0), np.full(count, z0 + height)
    vertices = np.stack([
        np.column_stack([p0, bottom]), np.column_stack([p1, bottom]),
        np.column_stack([p1, top]), np.column_stack([p0, top])], axis=1).reshape(-1, 3)
    # Along-wall coordinate continues from the segment's start so joints do not all line up.
    u0 = (p0[:, 0] + p0[:, 1]) / texture_metres
    u1 = u0 + length / texture_metres
    v1 = np.full(count, height / texture_metres)
    zeros = np.zeros(count)
    texcoords = np.stack([
        np.column_stack([u0, zeros]), np.column_stack([u1, zeros]),
        np.column_stack([u1, v1]), np.column_stack([u0, v1])], axis=1).reshape(-1, 2)
    base = (np.arange(count) * 4)[:, None]
    faces = np.concatenate([base + [0, 2, 1], base + [0, 3, 2]], axis=1).reshape(-1, 3)  # normal: to the left
    return MeshData(vertices, faces.astype(np.int32), texcoords)


def prism(polygon: shapely.Polygon, height: float, z0: float, texture_metres: float) -> MeshData:
    """A closed prism over a footprint polygon: side walls plus a triangulated roof."""
    polygon = shapely.orient_polygons(polygon)  # exterior counter-clockwise: outside lies to the right
    rings = [np.asarray(polygon.exterior.coords)] + [np.asarray(ring.coords) for ring in polygon.interiors]
    # Walls face outwards: the outside must lie on each segment's left, so walk the rings backwards.
    segments = np.concatenate([np.column_stack([ring[1:], ring[:-1]]) for ring in rings])
    sides = extrude_segments(segments, height, z0, texture_metres)
    return merge([sides, flat_polygon(polygon, z0 + height, texture_metres)])


def flat_polygon(polygon, z: float, texture_metres: float) -> MeshData:
    """A horizontal triangulated surface facing up (roofs, walkways), UVs in texture repeats."""
    triangles = [np.asarray(t.exterior.coords)[:3] for part in shapely.get_parts(polygon)
                 for t in shapely.get_parts(shapely.constrained_delaunay_triangles(part))]
    if not triangles:
        return merge([])
    xy = np.concatenate(triangles)
    faces = np.arange(len(xy)).reshape(-1, 3)
    # Delaunay triangles can come either way round: make each counter-clockwise (normal up).
    a, b, c = xy[faces[:, 0]], xy[faces[:, 1]], xy[faces[:, 2]]
    clockwise = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) < 0
    faces[clockwise] = faces[clockwise][:, [0, 2, 1]]
    return MeshData(np.column_stack([xy, np.full(len(xy), z)]), faces.astype(np.int32), xy / texture_metres)


def merge(meshes: list[MeshData]) -> MeshData:
    """One mesh from several (one MuJoCo geom draws faster than many)."""
    meshes = [mesh for mesh in meshes if not mesh.empty]
    if not meshes:
        return MeshData(np.zeros((0, 3)), np.zeros((0, 3), np.int32), np.zeros((0, 2)))
    offsets = np.cumsum([0] + [len(mesh.vertices) for mesh in meshes[:-1]])
    return MeshData(np.concatenate([mesh.vertices for mesh in meshes]),
                    np.concatenate([mesh.faces + offset for mesh, offset in zip(meshes, offsets, strict=True)]),
                    np.concatenate([mesh.texcoords for mesh in meshes]))


def mask_polygons(mask: np.ndarray, resolution: float, origin: tuple[float, float]):
    """The cells set in a grid mask (row 0 at the bottom) as shapely polygons with their holes, in metres."""
    import cv2  # only open-ground worlds need it

    contours, hierarchy = cv2.findContours(mask.astype(np.uint8), cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return shapely.MultiPolygon()
    parents = hierarchy[0][:, 3]
    rings = [(contour.reshape(-1, 2) + 0.5) * resolution + np.asarray(origin) if len(contour) >= 3 else None
             for contour in contours]
    holes: dict[int, list[np.ndarray]] = {}
    for ring, parent in zip(rings, parents, strict=True):
        if ring is not None and parent != -1:
            holes.setdefault(int(parent), []).append(ring)
    return shapely.unary_union([shapely.Polygon(ring, holes.get(index, [])).buffer(resolution / 2, join_style='mitre')
                                for index, (ring, parent) in enumerate(zip(rings, parents, strict=True))
                                if ring is not None and parent == -1])
