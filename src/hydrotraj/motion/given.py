"""A motion made elsewhere as a :class:`~hydrotraj.motion.trajectory.Trajectory`.

Given with rates and accelerations, the samples are the motion, shifted to start at 0 s.
Given as positions alone, the motion is the C² cubic spline through them (end slopes from the
parabolas through the first and last three samples: exact for a motion that is quadratic
there), sampled at the task's rate and at every given instant: its acceleration is linear
between the given instants, so its extremes are among the samples.

Shapes: t (N,); q, qd, qdd (N, n_ind).
"""

from __future__ import annotations

import numpy as np

from hydrotraj.motion.trajectory import (
    MAX_SAMPLES,
    SamplingError,
    Trajectory,
    sample_times,
)
from hydrotraj.splines import table_spline


def given_trajectory(
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray | None,
    qdd: np.ndarray | None,
    sample_rate_hz: float,
    label: str = "given",
) -> Trajectory:
    """The motion of (N,) instants ``t`` (s, from any start) and (N, n) positions, with their
    rates and accelerations or without (see the module docstring).

    Raises:
        SamplingError: the spline would need more samples than a run may have.
        TrajectoryError: arrays that are not a motion (shapes, non-finite values).
    """
    t = np.asarray(t, dtype=float) - float(t[0])
    if qd is not None and qdd is not None:
        return Trajectory.from_arrays(t, q, qd, qdd, label=label)
    spline = table_spline(t, q)
    grid = sample_times(np.array([0.0, t[-1]]), sample_rate_hz)
    instants = np.union1d(grid, t)
    if len(instants) > MAX_SAMPLES:
        raise SamplingError(
            "trajectory.sample_rate",
            f"the motion's {len(t):,} instants and {sample_rate_hz:g} Hz give "
            f"{len(instants):,} samples; at most {MAX_SAMPLES:,} are supported",
        )
    position, rate, acceleration = spline.derivatives(instants)
    return Trajectory.from_arrays(instants, position, rate, acceleration, label=label)


def stretched(trajectory: Trajectory, k: float) -> Trajectory:
    """The same samples ``k`` times slower (t -> k t): rates / k, accelerations / k²."""
    return Trajectory(
        trajectory.t * k,
        trajectory.q,
        trajectory.qd / k,
        trajectory.qdd / (k * k),
        trajectory.knots * k,
        trajectory.point_names,
        trajectory.waypoints,
        trajectory.label,
        trajectory.load_com_m,
        trajectory.notes,
    )
