"""The result of one evaluation: the arrays, the limits, the verdict and the names.

A :class:`Result` refers to nothing it was computed from but plain values (no case, no plant,
no Pinocchio pools), so it pickles and can travel back from a Dask worker.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.limits import ActuatorPressure, Limit
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.actuators import ActuatorDemand
from hydrotraj.physics.circuits import Circuit, PumpDemand
from hydrotraj.physics.dynamics import DynamicsResult
from hydrotraj.physics.energy import CycleEnergy, PowerFlow, cycle_energy, power_flow
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Layout
from hydrotraj.verdict import Verdict

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

    from hydrotraj.achieved import Achieved


@dataclass(frozen=True, eq=False)
class Result:
    """Everything computed along one trajectory (N samples) and the verdict.

    In Jupyter a result shows its verdict summary (``_repr_html_``); ``to_pandas()`` gives
    the time series, ``columns()`` the same as arrays.

    Attributes:
        state: motion, joint forces and demand (see :class:`~hydrotraj.physics.state.PlantState`).
        limits: every limit checked, with its ratio series.
        verdict: feasible or not, violations, margins, shortest duration if computed.
        layout: the names and structure of the machine.
        trajectory: the independent joints' motion (t, q, qd, qdd (N, n_ind), path points).
        t, duration_s: (N,) the sample instants and the run's total duration (s).
        q, qd, qdd: (N, nq) every joint's position, velocity, acceleration (rad, rad/s,
            rad/s²; m, m/s, m/s² for prismatic joints), coupled ones filled in.
        dynamics: tau, tau_static (N, nv), drive, drive_static (N, n_ind), wrenches if asked.
        actuators, pumps: demand per actuator and per pump, by name (pressure, flow (N,), ...).
        params: the parameters evaluated (SI).
        achieved: where a load-sensing pump cannot deliver the commanded flow, the motion
            that results (:mod:`hydrotraj.achieved`; filled in by a check, None otherwise).
        energy: the energy of the motion and where it goes (:mod:`hydrotraj.physics.energy`).
        load_position: (N, 3) the load point in the base frame (m): the load's centre of
            mass, or the load link's origin for the bare machine.
        load_velocity, load_speed: (N, 3) its velocity and (N,) its speed (m/s).
    """

    state: PlantState
    limits: tuple[Limit, ...]
    verdict: Verdict
    layout: Layout
    achieved: Achieved | None = None

    def __repr__(self) -> str:
        """One line (the arrays behind it would fill a screen; Jupyter shows the summary)."""
        v = self.verdict
        verdict = "FEASIBLE" if v.feasible else f"NOT FEASIBLE ({len(v.violations)} exceeded)"
        return (
            f"<Result {self.layout.machine!r}, {self.duration_s:g} s, {len(self.t)} samples: "
            f"{verdict}>"
        )

    @property
    def trajectory(self) -> Trajectory:
        """The independent joints' motion: t (N,), q/qd/qdd (N, n_ind), path points."""
        return self.state.trajectory

    @property
    def t(self) -> np.ndarray:
        """(N,) sample instants, s."""
        return self.state.trajectory.t

    @property
    def duration_s(self) -> float:
        return self.verdict.duration_s

    @property
    def q(self) -> np.ndarray:
        """(N, nq) every joint's position, coupled ones filled in (rad or m)."""
        return self.state.q

    @property
    def qd(self) -> np.ndarray:
        return self.state.qd

    @property
    def qdd(self) -> np.ndarray:
        return self.state.qdd

    @property
    def dynamics(self) -> DynamicsResult:
        return self.state.dynamics

    @property
    def actuators(self) -> dict[str, ActuatorDemand]:
        return self.state.actuators

    @property
    def pumps(self) -> dict[str, PumpDemand]:
        return self.state.pumps

    @property
    def params(self) -> Params:
        return self.state.params

    def circuit(self, pump: str) -> Circuit:
        """The circuit of a pump (its capacities, how its actuators' demands add up)."""
        for circuit in self.state.circuits:
            if circuit.name == pump:
                return circuit
        raise KeyError(
            f"no pump named {pump!r}; expected one of {[p.name for p in self.layout.pumps]}"
        )

    @cached_property
    def energy(self) -> CycleEnergy:
        """The energy of the motion and where it goes (J; computed when first asked for)."""
        return cycle_energy(self.state)

    def power_flow(self) -> PowerFlow:
        """Where the power goes at every sample (W): the terms :attr:`energy` integrates."""
        return power_flow(self.state)

    @property
    def load_position(self) -> np.ndarray:
        """(N, 3) the load point in the base frame (m): the load's centre of mass, or the load
        link's origin for the bare machine."""
        return self.state.load_position

    @property
    def load_velocity(self) -> np.ndarray:
        """(N, 3) the load point's velocity in the base frame (m/s)."""
        return self.state.load_velocity

    @property
    def load_speed(self) -> np.ndarray:
        """(N,) the load point's speed (m/s)."""
        return np.linalg.norm(self.state.load_velocity, axis=1)

    def sample_at(self, instant: float) -> int:
        """The index of the sample nearest ``instant`` (s); a path point's instant is a
        sample (the first of the two where the acceleration jumps)."""
        return int(np.argmin(np.abs(self.t - instant)))

    def limit(self, kind: str, component: str) -> Limit | None:
        """The limit of this kind on this component, or None if it is not checked."""
        return next((x for x in self.limits if x.kind == kind and x.component == component), None)

    def with_verdict(self, verdict: Verdict) -> Result:
        return dataclasses.replace(self, verdict=verdict)

    def columns(self) -> dict[str, np.ndarray]:
        """Time series by column name, SI units (the columns of ``timeseries.csv``)."""
        return timeseries_columns(self)

    def column_kinds(self) -> dict[str, str]:
        """What each time-series column is (its unit follows), by column name: ``time``,
        ``length``, ``speed``, ``angle``, ``angular_speed``, ``angular_acceleration``,
        ``acceleration``, ``force``, ``torque``, ``pressure``, ``flow``, ``power``,
        ``lever`` (m/rad) or ``dimensionless``."""
        return timeseries_kinds(self)

    def to_pandas(self) -> pandas.DataFrame:
        """The time series as a DataFrame, one row per sample (pandas is imported here)."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def figure_kinds(self) -> list[tuple[str, str | None]]:
        """The figures :meth:`plot` draws for this run, as (kind, component), in the report's
        order: ``("machine_side", None)``, ``("joint_motion", "boom")``,
        ``("drive_vs_time", "lift_cylinder")``, ``("pump_flow", "main_pump")``, ..."""
        from hydrotraj.report.figures import figure_kinds

        return figure_kinds(self)

    def plot(self, kind: str, component: str | None = None) -> Figure:
        """One of the report's figures of this run as a matplotlib Figure (not attached to
        pyplot: Jupyter shows it; ``fig.savefig(...)`` writes it).

        Args:
            kind: ``machine_side``, ``machine_top``, ``load_motion``, ``joint_motion``,
                ``drive_vs_time``, ``drive_vs_angle``, ``pump_flow``, ``pump_pressure`` or
                ``pump_power``.
            component: the joint, actuator or pump the figure is about (None for the
                machine and the load); :meth:`figure_kinds` lists them.

        Raises:
            ValueError: an unknown kind or component, naming what there is.
        """
        from hydrotraj.report.figures import draw

        return draw(self, kind, component).figure

    def _repr_html_(self) -> str:
        """The verdict summary Jupyter shows for a result (see :mod:`hydrotraj.report.notebook`)."""
        from hydrotraj.report.notebook import result_html

        return result_html(self)


def timeseries_columns(result: Result) -> dict[str, np.ndarray]:
    """Columns of ``timeseries.csv``: t, load.x/y/z (m) and load.speed (m/s) of the load
    point, q/qd/qdd/tau/tau_static per joint, drives, wrenches,
    per actuator length/lever/force/force_static/pressure/pressure_static/flow/ratio, per pump
    flow/pressure/power (SI)."""
    layout, dyn = result.layout, result.dynamics
    cols: dict[str, np.ndarray] = {"t": result.t}
    for c, axis in enumerate("xyz"):
        cols[f"load.{axis}"] = result.load_position[:, c]
    cols["load.speed"] = result.load_speed
    for prefix, values in (
        ("q", result.q),
        ("qd", result.qd),
        ("qdd", result.qdd),
        ("tau", dyn.tau),
        ("tau_static", dyn.tau_static),
    ):
        for k, name in enumerate(layout.joint_names):
            cols[f"{prefix}.{name}"] = values[:, k]
    for prefix, values in (("drive", dyn.drive), ("drive_static", dyn.drive_static)):
        for j, name in enumerate(layout.independent_names):
            cols[f"{prefix}.{name}"] = values[:, j]
    if dyn.wrenches is not None:
        for k, name in enumerate(layout.joint_names):
            for c, part in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
                cols[f"wrench.{name}.{part}"] = dyn.wrenches[:, k, c]
    for a in result.actuators.values():
        for part in ("length", "lever", "force", "force_static"):
            value = getattr(a, part)
            if value is not None:
                cols[f"{part}.{a.name}"] = value
        cols[f"pressure.{a.name}"] = a.pressure
        if a.pressure_static is not None:
            cols[f"pressure_static.{a.name}"] = a.pressure_static
        cols[f"flow.{a.name}"] = a.flow
        pressure_limit = result.limit(ActuatorPressure.kind, a.name)
        if pressure_limit is not None:
            cols[f"ratio.{a.name}"] = pressure_limit.ratio
    for p in result.pumps.values():
        cols[f"flow.{p.name}"] = p.flow
        cols[f"pressure.{p.name}"] = p.pressure
        cols[f"power.{p.name}"] = p.power
    return cols


_JOINT_KINDS = {
    # prefix: (revolute kind, prismatic kind)
    "q": ("angle", "length"),
    "qd": ("angular_speed", "speed"),
    "qdd": ("angular_acceleration", "acceleration"),
    "tau": ("torque", "force"),
    "tau_static": ("torque", "force"),
    "drive": ("torque", "force"),
    "drive_static": ("torque", "force"),
}


def timeseries_kinds(result: Result) -> dict[str, str]:
    """The kind of every column of :func:`timeseries_columns`, in the same order (see
    :meth:`Result.column_kinds`)."""
    layout = result.layout
    kinds = dict(zip(layout.joint_names, layout.joint_kinds, strict=True))
    found: dict[str, str] = {}
    for column in timeseries_columns(result):
        prefix, _, rest = column.partition(".")
        if column == "t":
            found[column] = "time"
        elif prefix == "load":
            found[column] = "speed" if rest == "speed" else "length"
        elif prefix in _JOINT_KINDS:
            revolute, prismatic = _JOINT_KINDS[prefix]
            found[column] = prismatic if kinds.get(rest) == "prismatic" else revolute
        elif prefix == "wrench":
            found[column] = "force" if rest.endswith((".fx", ".fy", ".fz")) else "torque"
        elif prefix == "lever":
            joint = next(a.joint for a in layout.actuators if a.name == rest)
            found[column] = "dimensionless" if kinds[joint] == "prismatic" else "lever"
        elif prefix in ("force", "force_static"):
            found[column] = "force"
        elif prefix in ("pressure", "pressure_static", "flow", "power"):
            found[column] = prefix.removesuffix("_static")
        elif prefix == "length":
            found[column] = "length"
        else:  # ratio
            found[column] = "dimensionless"
    return found
