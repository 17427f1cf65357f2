"""IPOPT (through CasADi, whose wheels ship it) on a programme given as numpy functions.

The objective, its gradient, the constraints and their sparse Jacobian are Python functions
of numpy arrays; CasADi's ``Callback`` wraps them so that ``nlpsol`` can call them, with the
Hessian approximated by limited-memory BFGS.

Shapes: z (Z,); constraints (C,); Jacobian values (E,) at ``rows``/``cols`` (column-major).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Solution:
    """What IPOPT returned: the unknowns, the objective, its status and iterations."""

    z: np.ndarray
    objective: float
    status: str
    iterations: int

    @property
    def converged(self) -> bool:
        return self.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True, eq=False)
class Programme:
    """min f(z) s.t. g(z) ≤ 0, lower ≤ z ≤ upper.

    Attributes:
        f, gradient: the objective and its (Z,) gradient; g: (C,) constraints;
        jacobian: (E,) values of g's Jacobian at (rows, cols), column-major.
    """

    f: Callable[[np.ndarray], float]
    gradient: Callable[[np.ndarray], np.ndarray]
    g: Callable[[np.ndarray], np.ndarray]
    jacobian: Callable[[np.ndarray], np.ndarray]
    rows: np.ndarray
    cols: np.ndarray
    constraints: int
    lower: np.ndarray
    upper: np.ndarray


def solve(programme: Programme, z0: np.ndarray, max_iter: int = 200, tol: float = 1e-6) -> Solution:
    """IPOPT from ``z0``; the last iterate whatever the status (the caller confirms it)."""
    import casadi as ca

    size, count = len(z0), programme.constraints
    pattern = ca.Sparsity.triplet(
        count, size, programme.rows.tolist(), programme.cols.tolist()
    )

    class _Jacobian(ca.Callback):
        def __init__(self, name: str, opts: dict) -> None:
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self) -> int:
            return 2

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int):
            return ca.Sparsity.dense(size, 1) if i == 0 else ca.Sparsity(count, 1)

        def get_sparsity_out(self, i: int):
            return pattern

        def eval(self, arg):
            return [ca.DM(pattern, programme.jacobian(np.asarray(arg[0]).ravel()))]

    class _Gradient(ca.Callback):
        def __init__(self, name: str, opts: dict) -> None:
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self) -> int:
            return 2

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int):
            return ca.Sparsity.dense(size, 1) if i == 0 else ca.Sparsity.dense(1, 1)

        def get_sparsity_out(self, i: int):
            return ca.Sparsity.dense(1, size)

        def eval(self, arg):
            return [ca.DM(programme.gradient(np.asarray(arg[0]).ravel())).T]

    class _Function(ca.Callback):
        """``f`` or ``g`` with its derivative."""

        def __init__(self, name: str, fn, out: int, derivative) -> None:
            ca.Callback.__init__(self)
            self.fn, self.out, self.derivative = fn, out, derivative
            self.construct(name, {})

        def get_n_in(self) -> int:
            return 1

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int):
            return ca.Sparsity.dense(size, 1)

        def get_sparsity_out(self, i: int):
            return ca.Sparsity.dense(self.out, 1)

        def eval(self, arg):
            return [ca.DM(np.atleast_1d(self.fn(np.asarray(arg[0]).ravel())))]

        def has_jacobian(self) -> bool:
            return True

        def get_jacobian(self, name, inames, onames, opts):
            self.keep = self.derivative(name, opts)  # CasADi does not own Python callbacks
            return self.keep

    f = _Function("f", programme.f, 1, _Gradient)
    g = _Function("g", programme.g, count, _Jacobian)
    z = ca.MX.sym("z", size)
    options = {
        "ipopt.hessian_approximation": "limited-memory",
        "ipopt.max_iter": max_iter,
        "ipopt.tol": tol,
        "ipopt.acceptable_tol": 1e-4,
        "ipopt.acceptable_iter": 5,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
    }
    solver = ca.nlpsol("plan", "ipopt", {"x": z, "f": f(z), "g": g(z)}, options)
    found = solver(
        x0=z0, lbx=programme.lower, ubx=programme.upper, lbg=-np.inf, ubg=np.zeros(count)
    )
    stats = solver.stats()
    return Solution(
        np.asarray(found["x"]).ravel(),
        float(found["f"]),
        str(stats.get("return_status", "")),
        int(stats.get("iter_count", 0)),
    )
