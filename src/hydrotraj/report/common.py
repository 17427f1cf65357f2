"""Formatting shared by the terminal view and the HTML report: titles, display units, demand
and capacity at the worst instant. Computes nothing new and prints nothing."""

from __future__ import annotations

import math

import numpy as np

from hydrotraj.hydraulics import relief_pressure_pa
from hydrotraj.machine import Machine
from hydrotraj.pipeline import RunResult
from hydrotraj.units import DISPLAY

LIMIT_TITLES = {
    "actuator_pressure": "pressure",
    "pump_flow": "pump flow",
    "pump_pressure": "pump pressure",
    "pump_power": "pump power",
    "stroke": "stroke",
    "table_range": "length table",
    "joint_limit": "joint limit",
}


def display(kind: str, value_si: float) -> str:
    unit, factor = DISPLAY[kind]
    return f"{value_si * factor:,.1f} {unit}"


def joint_value(kind: str, value: float) -> str:
    """A joint position as engineers read it: degrees for revolute, metres for prismatic."""
    if not math.isfinite(value):
        return "none"
    return f"{math.degrees(value):.1f}°" if kind == "revolute" else f"{value:.3f} m"


def _pump_capacity(machine: Machine, limit: str, component: str) -> tuple[str, float]:
    pump = next(p for p in machine.pumps if p.name == component)
    return {
        "pump_flow": ("flow", pump.max_flow_m3s),
        "pump_pressure": ("pressure", pump.p_relief_pa),
        "pump_power": ("power", pump.max_power_w),
    }[limit]


def demand_and_capacity(
    run: RunResult, limit: str, component: str, t_worst: float, ratio: float
) -> tuple[str, str]:
    """Demand at the worst instant and the capacity it is compared with, in display units."""
    machine = run.case.machine
    sample = int(np.clip(np.searchsorted(run.t, t_worst), 0, len(run.t) - 1))
    if limit == "stroke":
        size = machine.actuator(component).size
        length = run.actuators[component].length
        lo, hi = size.closed_length_m, size.closed_length_m + size.stroke_m
        return f"{length[sample]:.3f} m", f"{lo:.3f}–{hi:.3f} m"
    if limit == "table_range":
        act = machine.actuator(component)
        kind = machine.chain.joint_kinds[machine.chain.index(act.joint)]
        q = run.trajectory.q[sample, act.column]
        lo, hi = joint_value(kind, act.angle[0]), joint_value(kind, act.angle[-1])
        return joint_value(kind, q), f"table {lo}…{hi}"
    if limit == "joint_limit":
        k = machine.chain.index(component)
        kind = machine.chain.joint_kinds[k]
        lo, hi = machine.chain.limits[k]
        return joint_value(
            kind, run.q[sample, k]
        ), f"{joint_value(kind, lo)}…{joint_value(kind, hi)}"
    if limit == "actuator_pressure":
        kind, capacity = "pressure", relief_pressure_pa(machine.actuator(component))
    else:
        kind, capacity = _pump_capacity(machine, limit, component)
    if not math.isfinite(ratio):
        return "unbounded", display(kind, capacity)
    if not math.isfinite(capacity):
        return "", "unlimited"
    return display(kind, ratio * capacity), display(kind, capacity)


def shortest_display(duration_s: float) -> str:
    """A shortest duration for people: rounded *up* to 0.01 s, so typing it back stays feasible."""
    return f"{math.ceil(duration_s * 100 - 1e-9) / 100:.2f} s"
