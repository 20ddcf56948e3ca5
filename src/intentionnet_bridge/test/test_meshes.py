"""Wall and building meshes face the free side (MuJoCo culls back faces)."""

import numpy as np
import shapely

from intentionnet_bridge.sim.meshes import prism, wall_segments


def _normals(mesh):
    a, b, c = (mesh.vertices[mesh.faces[:, k]] for k in range(3))
    return np.cross(b - a, c - a), (a + b + c) / 3


def test_prism_faces_point_outwards_and_up():
    square = shapely.Polygon([(0, 0), (0, 4), (4, 4), (4, 0)])  # clockwise on purpose
    mesh = prism(square, 10.0, 0.0, 2.0)
    normals, centres = _normals(mesh)
    sides = np.abs(normals[:, 2]) < 1e-9
    outward = np.einsum('ij,ij->i', normals[sides, :2], centres[sides, :2] - 2.0)
    assert sides.sum() == 8 and (outward > 0).all()
    assert (normals[~sides, 2] > 0).all() and np.allclose(centres[~sides, 2], 10.0)


def test_wall_segments_keep_free_space_on_their_left():
    blocked = np.zeros((40, 60), bool)
    blocked[10:20, 15:45] = True
    blocked[30, 5:55] = True  # a one-cell wall
    segments = wall_segments(blocked, 0.1, (1.0, 2.0), 0.1)
    direction = segments[:, 2:] - segments[:, :2]
    left = np.column_stack([-direction[:, 1], direction[:, 0]]) / np.linalg.norm(direction, axis=1)[:, None]
    probes = (segments[:, :2] + segments[:, 2:]) / 2 + 0.15 * left  # beyond the 0.1 m simplification
    cols = np.floor((probes[:, 0] - 1.0) / 0.1).astype(int)
    rows = np.floor((probes[:, 1] - 2.0) / 0.1).astype(int)
    inside = (rows >= 0) & (rows < 40) & (cols >= 0) & (cols < 60)
    assert inside.all() and not blocked[rows, cols].any()
    assert len(segments) < 40  # outlines, not one face per cell edge
