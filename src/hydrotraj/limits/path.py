"""What the limits ask of the path speed along a path: the time-optimal solver's view.

On a path q(s) traversed with path acceleration u = s̈ and squared speed x = ṡ², every drive
is a(s) u + b(s) x + c(s) (:mod:`hydrotraj.physics.phase`) and every flow and joint speed is
proportional to ṡ. Each limit kind states its constraints at the points of a path
(:class:`AlongPath`) in TOPP-RA's canonical forms (those of toppra's constraint objects):

- **drive bands** (:class:`PathConstraints` ``bands``): lo ≤ drive ≤ hi per actuator, toppra's
  canonical form a u + b x + c = v, F v ≤ g with F = [1; −1], g = [hi; −lo]. The solver
  intersects the bands of every kind per actuator and makes two rows of each;
- **a bound on x** (``speed_limit``): x ≤ x_max, toppra's ``xbound``; the solver takes the
  least of every kind's;
- **rows** (``rows``): a u + b x + c ≤ 0, F = I, g = 0, for what is neither.

Numbers are in the solver's time unit ``unit_s`` (u and x in 1/unit², so that they are of order
one whatever the duration): a drive coefficient in SI is divided by unit_s², a flow per unit
path speed by unit_s.

Shapes: (G, m) rows for G points and m rows; bands, bounds (G,).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydrotraj.physics.phase import PathDynamics, PathMotion
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

NO_BOUND = 1e12
"""ṡ² bound (in solver units) standing for none: beyond any motion a machine makes."""


@dataclass(frozen=True, eq=False)
class Rows:
    """a u + b x + c ≤ 0 at G points: a, b, c (G, m); ``labels`` (m,) say whose row it is."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    labels: tuple[str, ...]

    @staticmethod
    def empty(points: int) -> Rows:
        none = np.zeros((points, 0))
        return Rows(none, none, none, ())

    def __add__(self, other: Rows) -> Rows:
        return Rows(
            np.hstack([self.a, other.a]),
            np.hstack([self.b, other.b]),
            np.hstack([self.c, other.c]),
            self.labels + other.labels,
        )

    def take(self, index: np.ndarray) -> Rows:
        """The rows at the points ``index`` (K,)."""
        return Rows(self.a[index], self.b[index], self.c[index], self.labels)

    def normalized(self) -> Rows:
        """Each row divided by |(a, b)|, so that its normal is a unit vector: the solvers
        work with absolute tolerances (distances in (u, x)) and a bounded search, and a row
        whose coefficients are tiny (near the ends of a rest-to-rest path, on a slow path)
        would read as infeasible. A row with a = b = 0 keeps only the sign of c (−1: always
        met)."""
        norm = np.hypot(self.a, self.b)
        flat = norm == 0.0
        safe = np.where(flat, 1.0, norm)
        c = np.where(flat, np.where(self.c > 0, 1.0, -1.0), self.c / safe)
        return Rows(self.a / safe, self.b / safe, c, self.labels)


@dataclass(frozen=True, eq=False)
class AlongPath:
    """A path at G points, as the limit kinds see it.

    Attributes:
        plant, params: the machine at its parameters.
        unit_s: the solver's time unit (s).
        motion: the path's motion and flows at the points; a :class:`PathDynamics` (with the
            drive coefficients) where constraints are asked, a :class:`PathMotion` suffices
            for speed limits.
        linearised_at: (G,) x (solver units) at which a constraint that is not linear in
            (u, x) is linearised (:attr:`Limit.linearised`); None: such constraints are left
            out.
        reachable: (G,) the largest x (solver units) a solution can reach at each point, or
            None: where even there a linearised constraint cannot bind, it may be left out.
    """

    plant: Plant
    params: Params
    unit_s: float
    motion: PathMotion
    linearised_at: np.ndarray | None = None
    reachable: np.ndarray | None = None

    @property
    def dynamics(self) -> PathDynamics:
        """The path dynamics at the points (raises TypeError where only the motion is known)."""
        if not isinstance(self.motion, PathDynamics):
            raise TypeError("these constraints need the path dynamics, not only its motion")
        return self.motion

    @property
    def points(self) -> int:
        return len(self.motion.s)


@dataclass(frozen=True, eq=False)
class PathConstraints:
    """One limit kind's constraints on (u, x) at the points of a path (solver units).

    Attributes:
        bands: per actuator, (lo, hi) (G,) the band its drive must stay within (N·m or N;
            ±inf where unbounded).
        rows: further rows a u + b x + c ≤ 0; None: none.
    """

    bands: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    rows: Rows | None = None
