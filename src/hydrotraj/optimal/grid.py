"""The path grid of the time-optimal parameterization.

A rest-to-rest path has q'(s) = 0 at both ends (q' grows like s for a cubic, like s² for a
quintic), so near them the speed bounds, (capacity / F(s))², fall steeply from infinity while
ṡ² follows a straight line between grid points (TOPP-RA enforces its constraints at grid
points only). The grid is therefore graded geometrically towards both ends, each step at most
:data:`END_RATIO` times the one before, from :data:`END_FIRST` up to where the uniform step
takes over; inside it is uniform, and it contains every path point and every value of s where
q'' jumps.

Shapes: the grid (G,), from 0 to 1, strictly increasing.
"""

from __future__ import annotations

import math

import numpy as np

from hydrotraj.motion.path import JointPath

END_FIRST = 1e-5
"""The first grid point after 0 (and the last before 1)."""
END_RATIO = 1.05
"""Growth of the steps away from the ends, until they reach the uniform step."""


def _graded(intervals: int, ratio: float) -> np.ndarray:
    """The graded points near s = 0: s_k = END_FIRST · r^k, whose step s_k (r − 1) grows
    until it reaches the uniform one."""
    h = 1.0 / intervals
    count = max(0, math.ceil(math.log(h / (END_FIRST * (ratio - 1.0))) / math.log(ratio)))
    ends = END_FIRST * ratio ** np.arange(count + 1)
    return ends[ends < 0.5]


def path_grid(path: JointPath, intervals: int = 1000, end_ratio: float = END_RATIO) -> np.ndarray:
    """(G,) grid for ``path``: ``intervals`` uniform steps, graded towards the ends (each
    step ``end_ratio`` times the one before), with the path points and the jumps of q''
    included."""
    ends = _graded(intervals, end_ratio)
    uniform = np.linspace(0.0, 1.0, intervals + 1)
    inner = uniform[(uniform > ends[-1]) & (uniform < 1.0 - ends[-1])] if len(ends) else uniform
    points = np.concatenate([[0.0, 1.0], ends, 1.0 - ends, inner, path.fractions, path.jumps])
    points = np.unique(np.clip(points, 0.0, 1.0))
    # Points closer than round-off would make zero-length stages.
    keep = np.r_[True, np.diff(points) > 1e-12]
    grid = points[keep]
    grid[-1] = 1.0
    return grid
