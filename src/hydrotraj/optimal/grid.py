"""The path grid of the time-optimal parameterization.

A rest-to-rest path has q'(s) = 0 at both ends, so the path speed may rise from zero within a
very short stretch of s: on a uniform grid the first and last steps would jump from rest to a
high speed between two grid points (TOPP-RA enforces its constraints at grid points only).
The grid is therefore uniform inside and halved geometrically towards both ends, and it
contains every path point and every value of s where q'' jumps.

Shapes: the grid (G,), from 0 to 1, strictly increasing.
"""

from __future__ import annotations

import numpy as np

from hydrotraj.motion.path import JointPath

END_LEVELS = 10
"""Halvings of the first and last interval: the smallest step is 2^-10 of the uniform one."""


def path_grid(path: JointPath, intervals: int = 300) -> np.ndarray:
    """(G,) grid for ``path``: ``intervals`` uniform steps, refined towards the ends, with the
    path points and the jumps of q'' included."""
    h = 1.0 / intervals
    ends = h * 0.5 ** np.arange(1, END_LEVELS + 1)
    points = np.concatenate(
        [np.linspace(0.0, 1.0, intervals + 1), ends, 1.0 - ends, path.fractions, path.jumps]
    )
    points = np.unique(np.clip(points, 0.0, 1.0))
    # Points closer than round-off would make zero-length stages.
    keep = np.r_[True, np.diff(points) > 1e-12]
    grid = points[keep]
    grid[-1] = 1.0
    return grid
