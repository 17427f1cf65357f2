"""A convex quadratic programme, solved by PIQP (or CasADi's own IPQP) through ``conic``.

    min ½ zᵀ H z + gᵀ z   s.t.   A z ≤ upper,   lower_z ≤ z ≤ upper_z

with H positive semidefinite and A sparse. The planner's steps are such programmes: a few
hundred unknowns and a few thousand rows, each row touching a few dozen of them. PIQP (a
proximal interior-point method, sparse) solves one in some ten milliseconds and needs no
feasible start; CasADi's wheels ship it (from 3.8). Where it is missing (an older CasADi),
CasADi's own interior-point solver IPQP takes the programme. A programme the solver does not
solve is reported as such (the planner then tries a smaller step).

Shapes: z (Z,); g, lower_z, upper_z (Z,); H (Z, Z); A (R, Z); upper (R,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SOLVERS = (
    ("piqp", {}),
    ("ipqp", {"print_iter": False, "print_header": False, "print_info": False}),
)
"""CasADi's conic plugins, the first one present used, with the options that keep them
quiet."""


@dataclass(frozen=True)
class QPSolution:
    """The solver's z (Z,) and whether it reports success (else z is its last iterate)."""

    z: np.ndarray
    success: bool


def _dm(matrix):
    """A scipy sparse matrix as CasADi's DM (compressed columns)."""
    import casadi as ca

    csc = matrix.tocsc()
    csc.sort_indices()
    sparsity = ca.Sparsity(csc.shape[0], csc.shape[1], csc.indptr.tolist(), csc.indices.tolist())
    return ca.DM(sparsity, csc.data)


def solve_qp(
    h, g: np.ndarray, a, upper: np.ndarray, lower_z: np.ndarray, upper_z: np.ndarray
) -> QPSolution:
    """The minimiser of the programme above (``h``, ``a``: scipy sparse matrices)."""
    import casadi as ca

    hessian, rows = _dm(h), _dm(a)
    name, quiet = next((item for item in SOLVERS if ca.has_conic(item[0])), SOLVERS[-1])
    solver = ca.conic(
        "plan_step",
        name,
        {"h": hessian.sparsity(), "a": rows.sparsity()},
        {"error_on_fail": False, **quiet},
    )
    found = solver(h=hessian, g=g, a=rows, lba=-np.inf, uba=upper, lbx=lower_z, ubx=upper_z)
    z = np.asarray(found["x"], dtype=float).ravel()
    success = bool(solver.stats().get("success", False)) and bool(np.all(np.isfinite(z)))
    return QPSolution(z, success)
