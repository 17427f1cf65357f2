"""The chord tests of the obstacle passage against brute force: 20 001 points along each
chord, any of them inside the obstacle (its own signed distance < 0), for random chords
around a box and a vertical cylinder, in a fixed random sequence (numpy's seeded
generator); and the kind's samples: both ends of a chord through it, none elsewhere."""

from __future__ import annotations

import numpy as np
import pytest

from hydrotraj.limits.obstacle_passage import _chord_meets, crossing_depth
from hydrotraj.plant.obstacles import Box, Cylinder

OBSTACLES = {
    "box": Box("box", (-0.5, -0.2, 0.0), (0.5, 0.2, 0.01)),
    "cylinder": Cylinder("post", (0.3, -0.1), 0.25, -0.5, 0.5),
}


def _brute(obstacle, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    t = np.linspace(0.0, 1.0, 20_001)
    pairs = zip(a, b, strict=True)
    return np.array([np.any(obstacle.distance(p + t[:, None] * (q - p)) < 0.0) for p, q in pairs])


@pytest.mark.parametrize("name", sorted(OBSTACLES))
def test_the_chord_test_agrees_with_brute_force(name: str) -> None:
    obstacle = OBSTACLES[name]
    rng = np.random.default_rng(7)
    a = rng.uniform(-1.0, 1.0, (400, 3))
    b = a + rng.normal(0.0, 0.6, (400, 3))
    b[:40, 2] = a[:40, 2]  # level chords
    b[40:60, :2] = a[40:60, :2]  # vertical chords
    exact = _chord_meets(obstacle, a, b)
    brute = _brute(obstacle, a, b)
    # Brute force can only miss a crossing (one shorter than its spacing), never invent one.
    assert np.all(exact[brute])
    missed = exact & ~brute
    assert missed.sum() <= 2
    assert exact.sum() >= 10 and (~exact).sum() >= 10, "the sample covers both cases"


def test_a_thin_wall_between_two_samples_marks_both() -> None:
    wall = Box("wall", (0.0, -1.0, -1.0), (1e-4, 1.0, 1.0))
    path = np.array([[-0.3, 0, 0], [-0.1, 0, 0], [0.1, 0, 0], [0.3, 0, 0], [0.3, 2.0, 0]])
    depth = crossing_depth(wall, path)
    assert np.flatnonzero(depth).tolist() == [1, 2]
    assert depth[1] == pytest.approx(1e-6)  # all 33 points along it miss the 0.1 mm wall
    inside = crossing_depth(wall, np.array([[-0.1, 0, 0], [5e-5, 0, 0], [0.1, 0, 0]]))
    assert not inside.any(), "a sample inside is the obstacle clearance's to report"
