"""hydrotraj: can this hydraulic manipulator carry this load along this path in this time?

The Python API is thin over the evaluation core (see docs/architecture.md)::

    from hydrotraj import Case, Task, case_from_dicts, check, evaluate, load_case
    case = load_case("machine.yaml", "task.yaml")      # None, None: the built-in example
    run = check(case, 6.0)                             # the task's profile over 6 s
    run.verdict.feasible, run.verdict.violations, run.to_pandas()

    heavier = case.params.replace("load.mass", "1600 kg")
    run = evaluate(case.plant, heavier, case.trajectory(10.0))   # the pure core

    case = case_from_dicts(machine, task)   # dicts with the files' content, checked alike
    case = Case(case.plant, heavier, Task(...))   # or the core's objects, checked at once

The names below are imported on first use, so that ``hydrotraj --help`` and other light
commands do not pay for Pinocchio, matplotlib or pandas.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.2.0"

_API = {
    "Case": "hydrotraj.case",
    "InputError": "hydrotraj.errors",
    "JointPath": "hydrotraj.motion.path",
    "ParameterError": "hydrotraj.plant.params",
    "Params": "hydrotraj.plant.params",
    "Plant": "hydrotraj.plant.plant",
    "Result": "hydrotraj.result",
    "Target": "hydrotraj.motion.task",
    "Task": "hydrotraj.motion.task",
    "Trajectory": "hydrotraj.motion.trajectory",
    "GridTimeLaw": "hydrotraj.motion.timelaw",
    "UniformTimeLaw": "hydrotraj.motion.timelaw",
    "case_from_dicts": "hydrotraj.files.build",
    "check": "hydrotraj.api",
    "evaluate": "hydrotraj.evaluation",
    "example_case": "hydrotraj.files.build",
    "example_dicts": "hydrotraj.files.build",
    "free_timing": "hydrotraj.api",
    "least_energy": "hydrotraj.api",
    "load_case": "hydrotraj.files.build",
    "loadchart": "hydrotraj.api",
    "optimize": "hydrotraj.api",
    "plan": "hydrotraj.api",
    "sample": "hydrotraj.motion.trajectory",
    "scan_durations": "hydrotraj.api",
    "shortest_duration": "hydrotraj.shortest",
    "size": "hydrotraj.api",
    "write_found_task": "hydrotraj.api",
    "write_proposed_machine": "hydrotraj.api",
}
__all__ = sorted(_API)


def __getattr__(name: str) -> Any:
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'hydrotraj' has no attribute {name!r}")
