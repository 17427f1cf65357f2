"""hydrotraj: can this hydraulic manipulator carry this load along this path in this time?

The Python API is thin over the pipeline stages (see docs/architecture.md)::

    from hydrotraj import load_case, evaluate
    case = load_case("machine.yaml", "task.yaml")   # None, None: the built-in example
    run = evaluate(case, 6.0)
    run.verdict.feasible, run.verdict.violations, run.to_pandas()

Heavy optional imports (matplotlib, pandas) happen only where they are needed.
"""

from hydrotraj.errors import InputError
from hydrotraj.pipeline import Case, RunResult, evaluate, load_case, prepare

__all__ = ["Case", "InputError", "RunResult", "evaluate", "load_case", "prepare"]
__version__ = "0.1.0"
