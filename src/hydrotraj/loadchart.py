"""The load chart of a machine: the largest load it holds at rest, over its reach.

Over a grid of outreach (the horizontal distance of the load's centre of mass from the slew
axis, m) × height (of the load's centre of mass above the base frame's origin, m), and per
extension state for a machine with telescopic stages (its prismatic independent joints: all
retracted, then each stage fully out in turn, in the chain's order), the largest load mass
the machine holds at rest with every actuator within its relief pressure and within its
share of its pump's relief, every stroke and joint range respected.

- **IK per grid position** (:func:`~hydrotraj.motion.ik.solve_point_with_note`, its quick
  search: the neighbouring position's solution first, then the IK's 24 seeds): the load's
  centre of mass at the position and, for a machine with joints beyond the position's three
  (a rotator, a tilt), yaw (then pitch) 0; the task's ``ik.branch``. A position no seed
  reaches, or where a stroke or a coupled joint's range is left, is out of reach: marked as
  such, never a capacity of zero.
- **Statics is linear in the load's mass** at a fixed pose: drive = d₀ + m·u, with d₀ the
  machine's own static drive and u the drive per kg of load, from one batched RNEA over all
  the poses at two masses. Each limit kind bounds m in closed form
  (:meth:`~hydrotraj.limits.base.Limit.static_load`: the edge of the actuator's drive band
  the load pushes it towards), so the largest load is the least of those bounds: exact, no
  bisection. The limit giving it is the limiting actuator of the position.
- **The rated lifting moment**: the largest load × g × outreach over the chart (N·m; t·m
  the load in tonnes times the outreach in metres), with where it is reached.
- **A dynamic factor** F ≥ 1 (default 1) divides every capacity (the static capacity is
  kept beside it), as a crane maker's chart allows for the dynamics of lifting.

Shapes: S extension states, H heights, R outreaches; capacities (S, H, R) kg.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.evaluation import evaluate
from hydrotraj.limits import collect_limits
from hydrotraj.motion.ik import PathPointError, branch_signs, solve_point_with_note
from hydrotraj.motion.task import Target
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.state import PlantState, demand_along, load_body_point
from hydrotraj.plant.linkage import LinkageError
from hydrotraj.plant.params import MASS, LoadParams, Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.verdict import RATIO_TOLERANCE

if TYPE_CHECKING:  # files/ comes after the load chart in the pipeline: the type only
    import pandas

    from hydrotraj.files.provenance import InputFile

DEFAULT_STEP_M = 0.5
"""Grid step of outreach and height (m)."""
STEP_BOUNDS_M = (0.05, 10.0)
"""The grid steps a chart may have (m)."""
MAX_POINTS = 20_000
"""Grid positions of a chart at most, over every extension state (bounded cost)."""
MAX_STAGES = 4
"""Telescopic stages a chart's extension states are made for at most."""
REACH_SAMPLES = 20_000
"""Joint configurations drawn per state to find the reach the grid spans."""
REACH_SEED = 20261222
"""The seed of those configurations: the same grid every time."""
REFERENCE_MASSES_KG = (1.0, 1001.0)
"""The two load masses the statics are evaluated at (the drive is linear in the mass)."""
POINT_LOAD = LoadParams(mass_kg=1.0, com_m=(0.0, 0.0, 0.0), box_m=(0.01, 0.01, 0.01), name="load")
"""The load without a task: a mass at the load link's origin (statics need no inertia; the
1 cm box only makes it a body)."""
OUT_OF_REACH = "out of reach"
"""Why a position has no capacity, when the IK found no pose for it."""


class ChartError(DomainError):
    """A chart that cannot be made as asked (a grid too fine, a stage without limits)."""


@dataclass(frozen=True)
class ChartState:
    """One extension state: a name for people and the stages' values (m)."""

    name: str
    joints: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True, eq=False)
class RatedMoment:
    """The largest load × g × outreach of a chart (or of one state), and where.

    Attributes:
        moment_nm: N·m; load_kg, outreach_m, height_m: the position that gives it.
        state: the extension state's index; outline: the machine at rest at that position
            (its evaluation at one pose, for the drawings).
    """

    moment_nm: float
    load_kg: float
    outreach_m: float
    height_m: float
    state: int
    outline: Result | None = None

    @property
    def tonne_metres(self) -> float:
        """The moment as crane makers rate it: t·m (load in t times outreach in m)."""
        return self.load_kg * self.outreach_m / 1000.0


@dataclass(frozen=True, eq=False)
class LoadChart:
    """The largest load at rest over a machine's reach (see the module docstring).

    Attributes:
        machine: the machine's name. load_name: the load the chart is for; load_com_m: its
            centre of mass in the load link's frame (m), the point the positions are of.
        outreach_m: (R,) from the slew axis (m); height_m: (H,) above the base (m).
        states: (S,) extension states (one, unnamed, without stages).
        capacity_kg: (S, H, R) the largest load, over the dynamic factor (kg); NaN where
            out of reach; 0 where the machine cannot hold even itself.
        static_kg: (S, H, R) the same before the dynamic factor.
        limiting: (S, H, R) what sets each capacity (``"lift_cylinder pressure"``), or why
            the position is out of reach.
        reachable: (S, H, R) whether the machine reaches the position within every limit of
            its geometry (joint ranges, strokes).
        q: (S, H, R, n_ind) the pose at each position (rad, m); NaN where out of reach.
        dynamic_factor: what the static capacities were divided by.
        gravity: |g| (m/s²); slewing: whether outreach is from a slew axis (else from the
            base, in the plane of the first joint).
        rated: the rated lifting moment of the chart; rated_by_state: (S,) of each state.
        joint_names, joint_kinds: the independent joints, the columns of ``q``, and their
            kinds (``revolute``, ``prismatic``).
        plant, params: the machine and the parameters the chart was made at (the load of
            the chart, its mass one of the reference masses).
        machine_source, task_source: where the machine and the task came from (None: no
            task); inputs: the files read, for the provenance.
    """

    machine: str
    load_name: str
    load_com_m: tuple[float, float, float]
    outreach_m: np.ndarray
    height_m: np.ndarray
    states: tuple[ChartState, ...]
    capacity_kg: np.ndarray
    static_kg: np.ndarray
    limiting: np.ndarray
    reachable: np.ndarray
    q: np.ndarray
    dynamic_factor: float
    gravity: float
    slewing: bool
    rated: RatedMoment | None
    rated_by_state: tuple[RatedMoment | None, ...]
    joint_names: tuple[str, ...]
    joint_kinds: tuple[str, ...]
    params: Params | None = None
    plant: Plant | None = None
    machine_source: str = "<machine>"
    task_source: str | None = None
    inputs: tuple[InputFile, ...] = ()

    def __repr__(self) -> str:
        """One line: the grid and the rated moment (the arrays would fill a screen)."""
        grid = f"{len(self.states)} × {len(self.height_m)} × {len(self.outreach_m)}"
        rated = (
            "nothing held"
            if self.rated is None
            else f"rated {self.rated.moment_nm / 1e3:.1f} kN·m ({self.rated.tonne_metres:.2f} t·m)"
        )
        return (
            f"<LoadChart {self.machine!r}, {grid} positions, F = {self.dynamic_factor:g}: {rated}>"
        )

    def at_outreach(self, state: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(R,) the least capacity over the reachable heights at each outreach (kg: the load
        it holds at any height there), and (R,) the greatest; NaN where no height is reached."""
        capacity = self.capacity_kg[state]
        with np.errstate(invalid="ignore"):
            reached = np.any(np.isfinite(capacity), axis=0)
            low = np.where(reached, np.nanmin(np.where(reached, capacity, 0.0), axis=0), np.nan)
            high = np.where(reached, np.nanmax(np.where(reached, capacity, 0.0), axis=0), np.nan)
        return low, high

    def rows(self) -> list[dict]:
        """One dict per grid position (SI): state, outreach_m, height_m, reachable,
        capacity_kg (None out of reach), static_capacity_kg, moment_nm, limiting, and the
        joints."""
        rows = []
        for s, state in enumerate(self.states):
            for h, height in enumerate(self.height_m):
                for r, outreach in enumerate(self.outreach_m):
                    capacity = float(self.capacity_kg[s, h, r])
                    known = math.isfinite(capacity)
                    row = {
                        "state": state.name,
                        "outreach_m": float(outreach),
                        "height_m": float(height),
                        "reachable": bool(self.reachable[s, h, r]),
                        "capacity_kg": capacity if known else None,
                        "static_capacity_kg": float(self.static_kg[s, h, r]) if known else None,
                        "moment_nm": capacity * self.gravity * float(outreach) if known else None,
                        "limiting": str(self.limiting[s, h, r]),
                    }
                    for j, name in enumerate(self.joint_names):
                        value = float(self.q[s, h, r, j])
                        row[f"q.{name}"] = value if math.isfinite(value) else None
                    rows.append(row)
        return rows

    def to_pandas(self) -> pandas.DataFrame:
        """One row per grid position (see :meth:`rows`; NaN where out of reach)."""
        import pandas as pd

        return pd.DataFrame(self.rows()).astype({"capacity_kg": float, "moment_nm": float})

    def to_dict(self) -> dict:
        """The chart as JSON: the machine, the load, the grid, the states with their rated
        moments, and every position (SI; capacity null where out of reach)."""

        def rated(moment: RatedMoment | None) -> dict | None:
            if moment is None:
                return None
            return {
                "moment_nm": moment.moment_nm,
                "moment_tm": moment.tonne_metres,
                "load_kg": moment.load_kg,
                "outreach_m": moment.outreach_m,
                "height_m": moment.height_m,
                "state": self.states[moment.state].name,
            }

        points = self.rows()
        per_state = len(points) // len(self.states)
        return {
            "machine": self.machine,
            "load": {"name": self.load_name, "com_m": list(self.load_com_m)},
            "dynamic_factor": self.dynamic_factor,
            "gravity_m_s2": self.gravity,
            "outreach_from": "the slew axis" if self.slewing else "the base",
            "outreach_m": self.outreach_m.tolist(),
            "height_m": self.height_m.tolist(),
            "rated": rated(self.rated),
            "states": [
                {
                    "name": state.name,
                    "joints": dict(state.joints),
                    "rated": rated(self.rated_by_state[s]),
                    "points": [
                        {k: v for k, v in p.items() if k != "state"}
                        for p in points[s * per_state : (s + 1) * per_state]
                    ],
                }
                for s, state in enumerate(self.states)
            ],
        }


# --- the grid ---------------------------------------------------------------------------------


def extension_states(plant: Plant) -> tuple[ChartState, ...]:
    """All stages retracted, then each telescopic stage (prismatic independent joint) fully
    out in turn, those before it staying out; one unnamed state without stages.

    Raises:
        ChartError: a stage without both limits, or more than :data:`MAX_STAGES`.
    """
    names, kinds = plant.independent_names, plant.independent_kinds
    stages = [j for j, kind in enumerate(kinds) if kind == "prismatic"]
    if not stages:
        return (ChartState(""),)
    if len(stages) > MAX_STAGES:
        raise ChartError("", f"a chart is made for at most {MAX_STAGES} telescopic stages")
    limits = plant.independent_limits
    for j in stages:
        if not np.all(np.isfinite(limits[j])):
            raise ChartError(
                f"dh.joints.{names[j]}.limits",
                f"a load chart needs the range of the telescopic stage '{names[j]}' (its "
                "extension states are its ends)",
            )
    states = []
    for out in range(len(stages) + 1):
        joints = tuple(
            (names[j], float(limits[j, 1] if i < out else limits[j, 0]))
            for i, j in enumerate(stages)
        )
        shown = ", ".join(f"{name} {value:g} m" for name, value in joints)
        states.append(ChartState(shown, joints))
    return tuple(states)


def _slew_frame(plant: Plant) -> tuple[bool, np.ndarray, np.ndarray, np.ndarray]:
    """(slewing, pivot (3,), outward (3,), up (3,)): a machine whose first joint turns about
    the vertical measures outreach from that axis (outward along the base's x made
    horizontal); any other from the base's origin, in the same direction."""
    chain = plant.fixed_chain
    up = np.asarray(chain.up, dtype=float)
    east = np.array([1.0, 0.0, 0.0]) - up[0] * up
    if np.linalg.norm(east) < 1e-9:
        east = np.array([0.0, 1.0, 0.0]) - up[1] * up
    east /= np.linalg.norm(east)
    axis = chain.rotation[0] @ chain.axis[0]
    slewing = not bool(chain.prismatic[0]) and abs(float(axis @ up)) > 1.0 - 1e-6
    pivot = np.asarray(chain.translation[0], dtype=float) if slewing else np.zeros(3)
    return slewing, pivot - (pivot @ up) * up, east, up


def _reach(
    plant: Plant, load: LoadParams, state: ChartState, sign: np.ndarray
) -> tuple[float, float, float, float]:
    """(outreach min, max, height min, max) (m) of the load's centre of mass over
    :data:`REACH_SAMPLES` joint configurations within the limits, on the branch."""
    slewing, pivot, east, up = _slew_frame(plant)
    limits = plant.independent_limits
    lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -math.pi)
    hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], math.pi)
    lo = np.where(sign > 0, np.maximum(lo, 0.0), lo)
    hi = np.where(sign < 0, np.minimum(hi, 0.0), hi)
    rng = np.random.default_rng(REACH_SEED)
    q_ind = lo + (hi - lo) * rng.random((REACH_SAMPLES, len(lo)))
    names = plant.independent_names
    for name, value in state.joints:
        q_ind[:, names.index(name)] = value
    q = plant.coupling.full(q_ind)
    position, _ = load_body_point(plant, load).motion(q, np.zeros_like(q))
    relative = position - pivot
    height = relative @ up
    horizontal = relative - height[:, None] * up
    outreach = np.linalg.norm(horizontal, axis=1) if slewing else horizontal @ east
    return float(outreach.min()), float(outreach.max()), float(height.min()), float(height.max())


def _axis(low: float, high: float, step: float, floor: float | None = None) -> np.ndarray:
    """Multiples of ``step`` from below ``low`` to above ``high`` (from ``floor`` at least)."""
    first = math.floor(low / step + 1e-9)
    if floor is not None:
        first = max(first, math.ceil(floor / step - 1e-9))
    last = math.ceil(high / step - 1e-9)
    return np.round(np.arange(first, last + 1) * step, 9)


def chart_grid(
    plant: Plant, load: LoadParams, states: tuple[ChartState, ...], sign: np.ndarray, step: float
) -> tuple[np.ndarray, np.ndarray]:
    """(R,) outreaches and (H,) heights (m), multiples of ``step`` spanning every state's
    reach (outreach from 0 for a slewing machine).

    Raises:
        ChartError: more than :data:`MAX_POINTS` positions over the states.
    """
    reaches = np.array([_reach(plant, load, state, sign) for state in states])
    slewing = _slew_frame(plant)[0]
    outreach = _axis(reaches[:, 0].min(), reaches[:, 1].max(), step, 0.0 if slewing else None)
    height = _axis(reaches[:, 2].min(), reaches[:, 3].max(), step)
    count = len(outreach) * len(height) * len(states)
    if count > MAX_POINTS:
        raise ChartError(
            "--step",
            f"a {step:g} m grid over this machine's reach has {count:,} positions "
            f"({len(states)} extension state(s)); at most {MAX_POINTS:,}: choose a coarser step",
        )
    return outreach, height


def _components(plant: Plant, state: ChartState) -> dict[str, float]:
    """The angles a grid position gives beside the load's position: one per free joint
    beyond the position's three (yaw, then pitch), each 0."""
    free = len(plant.independent_names) - len(state.joints)
    return dict(list({"yaw": 0.0, "pitch": 0.0}.items())[: max(0, min(free - 3, 2))])


def _solve_grid(
    plant: Plant,
    load: LoadParams,
    state: ChartState,
    outreach: np.ndarray,
    height: np.ndarray,
    sign: np.ndarray,
) -> np.ndarray:
    """(H, R, n_ind) the pose at each grid position, NaN where out of reach; row by row,
    each row in the direction the last one ended (a neighbour's pose is the first seed)."""
    _, pivot, east, up = _slew_frame(plant)
    loaded = plant.loaded_model(load)
    angles = _components(plant, state)
    q = np.full((len(height), len(outreach), len(plant.independent_names)), np.nan)
    previous = None
    for h, z in enumerate(height):
        order = range(len(outreach)) if h % 2 == 0 else range(len(outreach) - 1, -1, -1)
        for r in order:
            position = pivot + outreach[r] * east + z * up
            target = Target("grid", tuple(map(float, position)), joints=state.joints, **angles)
            try:
                solution = solve_point_with_note(
                    plant, loaded, 0, target, sign, previous, quick=True
                )
            except PathPointError:
                continue
            q[h, r] = previous = solution.q_ind
    return q


def _trim(reachable: np.ndarray) -> tuple[slice, slice]:
    """(heights, outreaches) of the (S, H, R) grid some state reaches, with one position out
    of reach kept around them (the edge of the reach is part of the chart)."""
    reached = reachable.any(axis=0)
    if not reached.any():
        return slice(None), slice(None)

    def span(mask: np.ndarray) -> slice:
        found = np.flatnonzero(mask)
        return slice(max(0, found[0] - 1), found[-1] + 2)

    return span(reached.any(axis=1)), span(reached.any(axis=0))


# --- the statics ------------------------------------------------------------------------------


def _at_rest(q_ind: np.ndarray) -> Trajectory:
    """(N, n_ind) poses as a trajectory at rest (one second apart, no rates)."""
    zero = np.zeros_like(q_ind)
    return Trajectory.from_arrays(np.arange(len(q_ind), dtype=float), q_ind, zero, zero)


def _states_at_rest(
    plant: Plant, params: Params, load: LoadParams, q_ind: np.ndarray
) -> tuple[PlantState, PlantState, np.ndarray]:
    """The machine at rest at every pose with the two reference loads, and (N,) whether each
    pose's linkages close (a four-bar at a dead point or apart is out of reach)."""
    closes = np.ones(len(q_ind), dtype=bool)
    while True:
        kept = np.flatnonzero(closes)
        try:
            states = [
                demand_along(
                    plant,
                    dataclasses.replace(params, load=dataclasses.replace(load, mass_kg=mass)),
                    _at_rest(q_ind[kept]),
                    along_motion=False,
                )
                for mass in REFERENCE_MASSES_KG
            ]
        except LinkageError as err:
            closes[kept[err.sample]] = False
            if not closes.any():
                raise
            continue
        return states[0], states[1], closes


def _capacities(
    plant: Plant, first: PlantState, second: PlantState
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N,) the largest load at each pose at rest (kg), (N,) what sets it, (N,) whether the
    pose keeps every geometric limit (stroke, ranges): the least of the limit kinds' bounds
    (:meth:`~hydrotraj.limits.base.Limit.static_load`), capped at the files' 1 000 t."""
    low, high = REFERENCE_MASSES_KG
    per_kg = (second.dynamics.drive_static - first.dynamics.drive_static) / (high - low)
    count = len(first.t)
    capacity = np.full(count, float(MASS.high))
    limiting = np.full(count, f"nothing below {MASS.show(MASS.high)}", dtype=object)
    within = np.ones(count, dtype=bool)
    beyond: list[tuple[np.ndarray, str]] = []
    for limit in collect_limits(plant, first, pointwise_only=True):
        if limit.geometric:
            outside = ~(limit.ratio <= 1.0 + RATIO_TOLERANCE)
            beyond.append((outside & within, f"beyond the {limit.title} of {limit.component}"))
            within &= ~outside
            continue
        bound = limit.static_load(per_kg, low)
        if bound is None:
            continue
        tighter = bound < capacity
        capacity = np.where(tighter, bound, capacity)
        limiting[tighter] = f"{limit.component} {limit.title}"
    alone = np.isneginf(capacity)
    limiting[alone] = [f"cannot hold even itself ({what})" for what in limiting[alone]]
    for outside, why in beyond:  # what geometry refuses is said first
        limiting[outside] = why
    return np.where(alone, 0.0, capacity), limiting, within


def _outline(plant: Plant, params: Params, q_ind: np.ndarray) -> Result:
    """The machine evaluated at rest at one pose (n_ind,): what the drawings draw."""
    zero = np.zeros((2, len(q_ind)))
    trajectory = Trajectory.from_arrays(
        np.array([0.0, 1.0]),
        np.vstack([q_ind, q_ind]),
        zero,
        zero,
        knots=np.array([0.0, 1.0]),
        point_names=("rated", "rated"),
        label="at rest",
    )
    return evaluate(plant, params, trajectory)


def _rated(
    plant: Plant,
    params: Params,
    chart: dict,
    states: list[int],
) -> RatedMoment | None:
    """The largest load × g × outreach over the given states, with its pose's outline."""
    capacity, q = chart["capacity_kg"], chart["q"]
    moment = np.where(
        np.isfinite(capacity), capacity * chart["gravity"] * chart["outreach_m"], -np.inf
    )
    moment[[s for s in range(len(capacity)) if s not in states]] = -np.inf
    if not np.any(np.isfinite(moment)) or np.max(moment) <= 0.0:
        return None
    s, h, r = np.unravel_index(int(np.argmax(moment)), moment.shape)
    return RatedMoment(
        float(moment[s, h, r]),
        float(capacity[s, h, r]),
        float(chart["outreach_m"][r]),
        float(chart["height_m"][h]),
        int(s),
        _outline(plant, params, q[s, h, r]),
    )


def load_chart(
    plant: Plant,
    params: Params,
    branch: tuple[tuple[str, str], ...] = (),
    *,
    step_m: float = DEFAULT_STEP_M,
    dynamic_factor: float = 1.0,
) -> LoadChart:
    """The load chart of ``plant`` at ``params``, for ``params.load`` (its centre of mass
    in the load link, its name; None: a point load at the load link's origin), with the
    IK on ``branch`` (the task's ``ik.branch``): see the module docstring.

    Raises:
        ChartError: a step outside :data:`STEP_BOUNDS_M`, a dynamic factor below 1 or not
            finite, a grid of more than :data:`MAX_POINTS` positions, a stage without limits.
        DomainError: a branch naming no independent joint (field ``ik.branch.<joint>``).
    """
    if not (math.isfinite(step_m) and STEP_BOUNDS_M[0] <= step_m <= STEP_BOUNDS_M[1]):
        low, high = STEP_BOUNDS_M
        raise ChartError("--step", f"expected a grid step from {low:g} m to {high:g} m")
    if not (math.isfinite(dynamic_factor) and 1.0 <= dynamic_factor <= 10.0):
        raise ChartError("--dynamic-factor", "expected a factor from 1 to 10 (1: static)")
    load = POINT_LOAD if params.load is None else params.load
    params = dataclasses.replace(params, load=load)
    plant.check(params)
    sign = branch_signs(plant, branch)
    states = extension_states(plant)
    outreach, height = chart_grid(plant, load, states, sign, step_m)
    n_ind = len(plant.independent_names)
    q = np.stack([_solve_grid(plant, load, state, outreach, height, sign) for state in states])
    static = np.full(q.shape[:3], np.nan)
    limiting = np.full(q.shape[:3], OUT_OF_REACH, dtype=object)
    reachable = np.zeros(q.shape[:3], dtype=bool)
    solved = np.flatnonzero(np.isfinite(q.reshape(-1, n_ind)[:, 0]))
    if solved.size:
        poses = q.reshape(-1, n_ind)[solved]
        first, second, closes = _states_at_rest(plant, params, load, poses)
        capacity, why, within = _capacities(plant, first, second)
        kept = solved[closes]
        flat_static, flat_why = static.reshape(-1), limiting.reshape(-1)
        flat_reach = reachable.reshape(-1)
        flat_why[solved[~closes]] = "its linkage cannot close there"
        flat_static[kept] = np.where(within, capacity, np.nan)
        flat_why[kept] = why
        flat_reach[kept] = within
    q[~reachable] = np.nan
    rows, columns = _trim(reachable)
    q, static = q[:, rows, columns], static[:, rows, columns]
    limiting, reachable = limiting[:, rows, columns], reachable[:, rows, columns]
    outreach, height = outreach[columns], height[rows]
    gravity = float(np.linalg.norm(plant.chain.model.gravity.linear))
    values = {
        "capacity_kg": static / dynamic_factor,
        "q": q,
        "gravity": gravity,
        "outreach_m": outreach,
        "height_m": height,
    }
    by_state = tuple(_rated(plant, params, values, [s]) for s in range(len(states)))
    best = max((m for m in by_state if m is not None), key=lambda m: m.moment_nm, default=None)
    return LoadChart(
        machine=plant.name,
        load_name=load.name,
        load_com_m=tuple(load.com_m),
        outreach_m=outreach,
        height_m=height,
        states=states,
        capacity_kg=static / dynamic_factor,
        static_kg=static,
        limiting=limiting,
        reachable=reachable,
        q=q,
        dynamic_factor=float(dynamic_factor),
        gravity=gravity,
        slewing=_slew_frame(plant)[0],
        rated=best,
        rated_by_state=by_state,
        joint_names=plant.independent_names,
        joint_kinds=plant.independent_kinds,
        params=params,
        plant=plant,
    )
