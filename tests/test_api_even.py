"""The Python API's shape: mappings where the JSON has mappings, tables where people want
them, one-line reprs, a public built-in example, one name per limit."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest

import hydrotraj
from hydrotraj import api
from hydrotraj.files.examples import write_example
from hydrotraj.limits import limit_name
from hydrotraj.report.files import run_document


@pytest.fixture(scope="module")
def case():
    return hydrotraj.example_case()


@pytest.fixture(scope="module")
def six(case):
    return api.check(case, 6.0)


def test_margins_are_the_jsons_mapping(case, six):
    margins = six.verdict.margins
    assert isinstance(margins, Mapping)
    document = run_document(case, six, provenance=False)
    assert dict(margins) == pytest.approx(document["margins"])
    assert list(margins) == list(document["margins"])  # worst first, as in the JSON
    assert margins["main_pump"] == pytest.approx(1.371, abs=1e-3)
    with pytest.raises(TypeError):
        margins["main_pump"] = 0.0  # type: ignore[index]
    assert [(m.limit, m.component) for m in six.verdict.limits] == [
        (e["limit"], e["component"]) for e in document["limits"]
    ]


def test_tables_of_violations_limits_and_margins(six):
    v = six.verdict
    spans = sum(len(x.spans) for x in v.violations)
    frame = v.violations.to_pandas()
    assert len(frame) == spans and set(frame["limit"]) == {x.limit for x in v.violations}
    assert (frame["t_start"] < frame["t_end"]).all()
    limits = v.limits.to_pandas()
    assert len(limits) == len(v.limits) and limits["worst_ratio"].is_monotonic_decreasing
    margins = v.margins.to_pandas()
    assert dict(zip(margins["component"], margins["worst_ratio"], strict=True)) == dict(v.margins)


def test_tables_of_an_optimize_run_and_a_sizing(case):
    fastest = api.optimize(case)
    frame = fastest.to_pandas()
    assert len(frame) == len(fastest.result.t)
    assert frame["s"].iloc[0] == 0.0 and frame["s"].iloc[-1] == pytest.approx(1.0)
    assert np.all(np.diff(frame["s"].to_numpy()) >= -1e-12)
    assert "pressure.lift_cylinder" in frame.columns
    sizing = api.size(case, 6.0)
    table = sizing.to_pandas()
    named = {n.parameter for n in sizing.needs} | set(sizing.proposal.changes)
    assert set(table["parameter"]) == named
    row = table[table["parameter"] == "actuators.lift_cylinder.bore"].iloc[0]
    assert row["proposed"] == sizing.proposal.changes["actuators.lift_cylinder.bore"]


def test_reprs_are_one_short_line(case, six):
    sizing = api.size(case, 6.0)
    objects = [
        case, case.plant, six, six.verdict, six.trajectory, six.state, sizing,
        sizing.proposal, api.optimize(case), api.scan_durations(case, [8.0, 10.0]),
    ]  # fmt: skip
    for item in objects:
        text = repr(item)
        assert "\n" not in text and len(text) < 320, (type(item).__name__, len(text))
    assert "Example 5-DOF truck loader crane" in repr(case)


def test_the_built_in_examples_are_public(tmp_path):
    machine, task = write_example(tmp_path / "ext", crane="extension")
    from_files = api.load_case(machine, task)
    example = hydrotraj.example_case("extension")
    assert example.params == from_files.params and example.task == from_files.task
    assert [f.sha256 for f in example.inputs] == [f.sha256 for f in from_files.inputs]
    machine_dict, task_dict = hydrotraj.example_dicts()
    assert (
        hydrotraj.case_from_dicts(machine_dict, task_dict).params
        == api.load_case(None, None).params
    )
    with pytest.raises(hydrotraj.InputError, match="unknown example"):
        hydrotraj.example_case("tower")


def test_one_name_per_limit(case, six):
    """Each limit's scaling bound says its name as the tables do: what sets the shortest
    duration reads like the limit in the violations table."""
    for limit in six.limits:
        bound = limit.scale_bound(1.0)
        if bound.reason and math.isfinite(bound.k):
            assert bound.reason == limit_name(limit.kind, limit.component)
    assert six.verdict.shortest_reason == "main_pump flow"
    lifted = api.check(case.replace("pumps.main_pump.max_flow", "1000 L/min"), 6.0)
    assert lifted.verdict.shortest_reason in {
        limit_name(m.limit, m.component) for m in lifted.verdict.limits
    }
