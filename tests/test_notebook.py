"""examples/quickstart.ipynb runs clean, headlessly, and says what the same API calls say.

Its code cells are executed in order in one namespace, as a kernel would (no Jupyter
needed): a cell's last expression is evaluated and, where it has one, its ``_repr_html_`` is
called, as the notebook would display it.
"""

from __future__ import annotations

import ast
import json
import linecache
import warnings
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pytest

from hydrotraj import api

NOTEBOOK = Path(__file__).parents[1] / "examples" / "quickstart.ipynb"


def _code_cells(path: Path) -> list[str]:
    notebook = json.loads(path.read_text("utf-8"))
    assert notebook["nbformat"] == 4
    cells = [c for c in notebook["cells"] if c["cell_type"] == "code"]
    # Stored outputs would go stale (and bloat diffs): the notebook is kept without them.
    assert all(c["outputs"] == [] and c["execution_count"] is None for c in cells)
    return ["".join(c["source"]) for c in cells]


def _run_cell(source: str, namespace: dict[str, Any], index: int) -> Any:
    """Execute a cell; return its last expression's value (None if it ends in a statement)."""
    name = f"<quickstart.ipynb cell {index}>"
    # A failing cell's traceback shows its lines.
    linecache.cache[name] = (len(source), None, source.splitlines(keepends=True), name)
    tree = ast.parse(source, filename=name)
    last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    exec(compile(tree, name, "exec"), namespace)
    if last is None:
        return None
    return eval(compile(ast.Expression(last.value), name, "eval"), namespace)


@pytest.fixture(scope="module")
def executed(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], list[Any]]:
    """The namespace after every code cell, and each cell's displayed value (its HTML when
    it has ``_repr_html_``)."""
    matplotlib.use("Agg")
    monkeypatch = pytest.MonkeyPatch()
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path_factory.mktemp("notebook"))
    namespace: dict[str, Any] = {"__name__": "__main__"}
    shown = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for i, source in enumerate(_code_cells(NOTEBOOK)):
                value = _run_cell(source, namespace, i)
                html = getattr(value, "_repr_html_", None)
                shown.append(html() if callable(html) else value)
    finally:
        monkeypatch.undo()
    # Clean: a warning would show in the notebook as a red box.
    assert [str(w.message) for w in caught] == []
    return namespace, shown


def test_the_notebook_runs_clean_and_is_headless(executed) -> None:
    namespace, shown = executed
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    assert matplotlib.get_backend().lower() == "agg"
    assert isinstance(namespace["fig"], Figure) and namespace["fig"].axes
    assert isinstance(namespace["side"], Figure) and namespace["side"].axes
    assert isinstance(namespace["scan_figure"], Figure) and namespace["scan_figure"].axes
    # The results shown are their verdict summaries.
    summaries = [s for s in shown if isinstance(s, str) and "hydrotraj-result" in s]
    assert summaries[0] == namespace["run"]._repr_html_() and "NOT FEASIBLE" in summaries[0]
    assert namespace["heavy_run"]._repr_html_() in summaries
    plt.close("all")


def test_the_notebook_gives_what_the_api_gives(executed) -> None:
    namespace, _ = executed
    case = api.load_case(None, None)
    run6, run10 = api.check(case, 6.0), api.check(case, 10.0)
    assert not namespace["run"].verdict.feasible and not run6.verdict.feasible
    assert namespace["run10"].verdict.feasible and run10.verdict.feasible
    for ours, theirs in ((namespace["run"], run6), (namespace["run10"], run10)):
        assert [m.worst_ratio for m in ours.verdict.limits] == [
            m.worst_ratio for m in theirs.verdict.limits
        ]
        assert ours.verdict.shortest_duration_s == theirs.verdict.shortest_duration_s
    np.testing.assert_array_equal(namespace["run"].to_pandas()["t"], run6.t)
    # The dict-built case is the example with a 1000 kg pallet; the misspelt field is named.
    assert namespace["heavy"].params.load.mass_kg == 1000.0
    assert namespace["refused"].startswith("<task dict>: load.mass: required field is missing")
    assert "load.mas: unknown field 'mas'; did you mean 'mass'?" in namespace["refused"]
    # evaluate does not search for the shortest duration.
    heavier = case.params.replace("load.mass", "1600 kg")
    core = api.evaluate(case.plant, heavier, case.trajectory(10.0))
    assert namespace["core_run"].verdict.feasible == core.verdict.feasible
    assert namespace["core_run"].verdict.shortest_duration_s is None
    assert namespace["core_run"].params.load.mass_kg == 1600.0
    # The scan's shortest duration is the check's.
    assert namespace["scan"].shortest_s == run6.verdict.shortest_duration_s
