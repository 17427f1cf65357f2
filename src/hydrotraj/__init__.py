"""hydrotraj: can this hydraulic manipulator carry this load along this path in this time?

The Python API is thin over the pipeline stages (see docs/architecture.md)::

    from hydrotraj import load_case, evaluate
    case = load_case("machine.yaml", "task.yaml")   # None, None: the built-in example
    run = evaluate(case, 6.0)
    run.verdict.feasible, run.verdict.violations, run.to_pandas()

The names below are imported on first use, so that ``hydrotraj --help`` and other light
commands do not pay for Pinocchio, matplotlib or pandas.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_API = {
    "Case": "hydrotraj.pipeline",
    "RunResult": "hydrotraj.pipeline",
    "evaluate": "hydrotraj.pipeline",
    "load_case": "hydrotraj.pipeline",
    "prepare": "hydrotraj.pipeline",
    "InputError": "hydrotraj.errors",
}
__all__ = sorted(_API)


def __getattr__(name: str) -> Any:
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'hydrotraj' has no attribute {name!r}")
