"""RDP simplification matches its recursive definition (Ramer 1972, Douglas-Peucker 1973)."""

import itertools

import numpy as np
import pytest

from intentionnet_planner.intentions.dlm import rdp


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point to the segment a-b."""
    ab = b - a
    t = np.clip(((points - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
    return np.hypot(*(points - (a + t[:, None] * ab)).T)


def rdp_by_definition(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Keep the ends; if the farthest point from the chord is beyond tolerance, split there and recurse."""
    if len(points) < 3:
        return points
    distances = segment_distance(points[1:-1], points[0], points[-1])
    farthest = int(np.argmax(distances)) + 1
    if distances[farthest - 1] <= tolerance:
        return points[[0, -1]]
    left = rdp_by_definition(points[:farthest + 1], tolerance)
    right = rdp_by_definition(points[farthest:], tolerance)
    return np.vstack([left[:-1], right])


@pytest.mark.parametrize('seed', range(10))
@pytest.mark.parametrize('tolerance', [0.05, 0.5, 2.0])
def test_rdp_equals_the_recursive_definition_on_random_walks(seed, tolerance):
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(size=(200, 2)), axis=0)
    np.testing.assert_allclose(rdp(points, tolerance), rdp_by_definition(points, tolerance))


def test_every_dropped_point_lies_within_tolerance_of_the_simplified_line():
    rng = np.random.default_rng(7)
    points = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    simplified = rdp(points, 1.0)
    distances = np.min([segment_distance(points, a, b) for a, b in itertools.pairwise(simplified)], axis=0)
    assert distances.max() <= 1.0 + 1e-9
    np.testing.assert_array_equal(simplified[[0, -1]], points[[0, -1]])


def test_a_staircase_a_star_path_becomes_its_corner():
    rising = [[k + half, k + 1] for k in range(10) for half in (0, 1)]  # (0,1), (1,1), (1,2), ... (10,10)
    stairs = np.array([[0, 0], *rising, *[[10 - k, 10 + k] for k in range(1, 11)]], float)
    simplified = rdp(stairs, 0.75)
    np.testing.assert_allclose(simplified, [[0, 0], [10, 10], [0, 20]])
    assert len(simplified) == 3
