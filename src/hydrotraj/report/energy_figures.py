"""Figures of a run's energy and of the motion a saturated load-sensing pump gives.

- Energy: where the pumps' shaft energy of the cycle goes (kJ), as stacked bars: one for the
  whole machine by kind (the work on the load, compensators, metering edges, counterbalance
  valves, return lines, the actuators' own losses, the pumps' own), one per section (its
  work and losses), and the change of potential energy of the load and the machine beside.
- Achieved: each joint's progress along its commanded motion (the commanded instant it is
  at) against time, commanded and achieved; below, the delay (flow sharing) or the load's
  distance from its commanded path (priority), mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.physics.energy import LOSS_KINDS
from hydrotraj.report.figures import (
    DEMAND_COLOR,
    LIMIT_COLOR,
    Drawn,
    figure_file_name,
    new_figure,
)

if TYPE_CHECKING:
    from hydrotraj.result import Result

KIND_COLORS = {
    "work": "#1b5e20",
    "compensator": "#c62828",
    "metering": "#ef6c00",
    "counterbalance": "#6a1b9a",
    "return": "#00838f",
    "actuators": "#8d6e63",
    "pump": "#546e7a",
}
KIND_TITLES = {
    "work": "work on the load",
    "compensator": "compensators",
    "metering": "metering edges",
    "counterbalance": "counterbalance valves",
    "return": "return lines",
    "actuators": "actuators (leakage, friction)",
    "pump": "pumps (1/η − 1)",
}


def energy_breakdown(run: Result) -> Drawn:
    """Stacked bars of where the shaft energy goes (kJ): the machine, then each section."""
    energy = run.energy
    fig, (ax,) = new_figure(height_in=4.8)
    labels = ["all pumps", *energy.sections]
    kinds = ("work", *LOSS_KINDS)
    rows = [[energy.kinds[kind] / 1e3 for kind in kinds]]
    for terms in energy.sections.values():
        section = {
            "work": terms["work"],
            "compensator": terms["compensator"],
            "metering": terms["metering"],
            "counterbalance": terms["counterbalance"],
            "return": terms["return"],
            "actuators": terms["leakage"] + terms["friction"],
            "pump": 0.0,
        }
        rows.append([section[kind] / 1e3 for kind in kinds])
    values = np.array(rows)
    y = np.arange(len(labels))[::-1]
    # Negative parts (a load that gives energy back, the ideal circuit's throttling term
    # where its pump pressure lies below a section's inlet) are drawn left of zero.
    for sign in (1.0, -1.0):
        left = np.zeros(len(labels))
        for k, kind in enumerate(kinds):
            part = np.where(sign * values[:, k] > 0, values[:, k], 0.0)
            label = KIND_TITLES[kind] if sign > 0 else None
            ax.barh(y, part, left=left, color=KIND_COLORS[kind], label=label, height=0.6)
            left = left + part
    shaft = energy.shaft_j / 1e3
    ax.axvline(shaft, color=LIMIT_COLOR, lw=1.2, ls="--", label=f"pump shaft {shaft:.1f} kJ")
    potential = (energy.potential_load_j + energy.potential_machine_j) / 1e3
    ax.axvline(potential, color=DEMAND_COLOR, lw=1.0, ls=":", label=f"ΔPE {potential:.1f} kJ")
    ax.set_yticks(y, labels)
    ax.set_xlabel("energy per cycle (kJ)")
    title = f"Energy of the cycle, T = {run.duration_s:g} s: {shaft:.1f} kJ at the pump shafts"
    ax.set_title(title, fontsize=11, loc="left")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, framealpha=0.95)
    return Drawn(fig, title, figure_file_name(run, "machine", "energy"))


def achieved_motion(run: Result) -> Drawn:
    """Commanded against achieved: each joint's progress, and the delay or the deviation."""
    achieved = run.achieved
    assert achieved is not None
    fig, (top, bottom) = new_figure(rows=2, height_in=6.0)
    end = max(achieved.duration_s, achieved.commanded_s)
    top.plot([0.0, achieved.commanded_s], [0.0, achieved.commanded_s], color="0.5", lw=1.2,
             ls="--", label="commanded")  # fmt: skip
    names = run.layout.independent_names
    if achieved.mode == "flow sharing":
        top.plot(achieved.t, achieved.progress[:, 0], color=DEMAND_COLOR, lw=1.6,
                 label="achieved (every joint)")  # fmt: skip
        bottom.plot(achieved.t, achieved.delay, color=LIMIT_COLOR, lw=1.4)
        bottom.set_ylabel("delay (s)")
    else:
        for j, name in enumerate(names):
            top.plot(achieved.t, achieved.progress[:, j], lw=1.4, label=f"achieved: {name}")
        bottom.plot(achieved.t, 1e3 * achieved.path_deviation, color=LIMIT_COLOR, lw=1.4)
        bottom.set_ylabel("load off its path (mm)")
    top.set_ylabel("commanded instant reached (s)")
    bottom.set_xlabel("time (s)")
    bottom.set_xlim(0.0, end)
    pumps = ", ".join(achieved.pumps)
    title = (
        f"Achieved with {achieved.mode} ({pumps} saturated): {achieved.duration_s:.2f} s "
        f"for the commanded {achieved.commanded_s:g} s"
    )
    top.set_title(title, fontsize=11, loc="left", color=LIMIT_COLOR)
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, framealpha=0.95)
    return Drawn(fig, title, figure_file_name(run, "machine", "achieved"))
