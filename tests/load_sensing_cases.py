"""Load-sensing test cases: the tests' machines with their pumps turned into load-sensing
circuits, and the two-section mast (tests/data/load_sensing/mast_2dof.yaml)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from hydrotraj.case import Case
from hydrotraj.files.build import case_from_dicts

DATA = Path(__file__).parent / "data"
MAST = DATA / "load_sensing" / "mast_2dof.yaml"
MAST_TASK = DATA / "load_sensing" / "mast_2dof_task.yaml"


def read(path: Path) -> dict[str, Any]:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


def as_load_sensing(
    machine: dict[str, Any],
    compensator: str = "post",
    counterbalance: bool = True,
    margin: str = "15 bar",
    metering: str = "10 bar",
) -> dict[str, Any]:
    """A machine dict with every pump a load-sensing one: each fed actuator a section with
    ``compensator`` and ``metering``; with ``counterbalance`` every cylinder's piston side
    held by a valve (pilot ratio 3, setting 1.3 × the pump's relief); every cylinder's return
    line at 4 bar (so that the return pressure's terms count)."""
    machine = copy.deepcopy(machine)
    motors = {a["name"] for a in machine.get("actuators", []) if a["type"] == "motor"}
    for actuator in machine.get("actuators", []):
        if actuator["name"] not in motors:
            actuator["return_pressure"] = "4 bar"
    for pump in machine.get("pumps", []):
        pump["type"] = "load_sensing"
        pump["load_sensing_margin"] = margin
        pump["standby_pressure"] = "20 bar"
        relief = float(str(pump["relief_pressure"]).split()[0])
        sections = {}
        for name in pump["feeds"]:
            section: dict[str, Any] = {
                "compensator": compensator,
                "metering_pressure_drop": metering,
            }
            if counterbalance and name not in motors:
                section["counterbalance"] = {
                    "side": "piston",
                    "pilot_ratio": 3,
                    "setting": f"{1.3 * relief:.1f} bar",
                }
            sections[name] = section
        pump["sections"] = sections
    return machine


def mast_case(compensator: str = "post", max_flow: str | None = None, task=None) -> Case:
    """The two-section mast on a load-sensing pump, its sections ``compensator``."""
    machine = read(MAST)
    pump = machine["pumps"][0]
    for section in pump["sections"].values():
        section["compensator"] = compensator
    if max_flow is not None:
        pump["max_flow"] = max_flow
    return case_from_dicts(machine, read(MAST_TASK) if task is None else task)
