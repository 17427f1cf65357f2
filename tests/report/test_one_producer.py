"""One command's results for one set of inputs per output folder: another command's, other
inputs', or a sweep's folder is refused before any work, saying which, and nothing in it
changes; ``--force`` replaces another command's results, keeping the user's files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hydrotraj.errors import InputError
from hydrotraj.files.examples import write_example
from hydrotraj.report.publish import MANIFEST, Producer, publishing

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True, timeout=300)


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture()
def checked(tmp_path: Path) -> tuple[Path, Path, Path]:
    machine, task, _ = write_example(tmp_path / "files", False)
    out = tmp_path / "out"
    done = run("check", str(machine), str(task), "-d", "6s", "--out", str(out), "--no-figures")
    assert done.returncode == 0, done.stderr
    return machine, task, out


def test_the_manifest_names_the_command_and_its_inputs(checked):
    machine, _, out = checked
    producer = json.loads((out / MANIFEST).read_text())["producer"]
    assert producer["command"] == "check"
    assert [f["role"] for f in producer["inputs"]] == ["machine", "task"]
    assert producer["inputs"][0]["path"] == str(machine)


def test_another_command_is_refused_and_nothing_changes(checked):
    machine, task, out = checked
    before = _tree(out)
    refused = run("optimize", str(machine), str(task), "--out", str(out), "--no-figures")
    assert refused.returncode == 2
    assert "holds the results of hydrotraj check" in refused.stderr
    assert "--force" in refused.stderr and "Traceback" not in refused.stderr
    chart = run("loadchart", str(machine), "--out", str(out), "--step", "1 m")
    assert chart.returncode == 2 and "hydrotraj check" in chart.stderr
    assert _tree(out) == before


def test_other_inputs_are_refused_the_same_ones_add_durations(checked):
    machine, task, out = checked
    again = run("check", str(machine), str(task), "-d", "10s", "--out", str(out), "--no-figures")
    assert again.returncode == 0, again.stderr
    assert (out / "6s").is_dir() and (out / "10s").is_dir()
    machine.write_text(machine.read_text().replace("bore: 100 mm", "bore: 110 mm"))
    before = _tree(out)
    refused = run("check", str(machine), str(task), "-d", "6s", "--out", str(out))
    assert refused.returncode == 2 and "of other inputs" in refused.stderr
    assert _tree(out) == before


def test_force_replaces_another_commands_results_keeping_the_users(checked):
    machine, task, out = checked
    (out / "6s" / "notes.txt").write_text("mine")
    (out / "mine.txt").write_text("mine too")
    done = run("optimize", str(machine), str(task), "--out", str(out), "--no-figures", "--force")
    assert done.returncode == 0, done.stderr
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["producer"]["command"] == "optimize"
    assert all(f.startswith(("time-optimal/", "report.html")) for f in manifest["files"])
    assert not (out / "6s" / "verdict.json").exists()
    assert not (out / "6s" / "timeseries.csv").exists()
    assert (out / "6s" / "notes.txt").read_text() == "mine"
    assert (out / "mine.txt").read_text() == "mine too"
    assert (out / "time-optimal" / "verdict.json").is_file()


def test_a_sweeps_folder_is_refused_to_the_other_commands(tmp_path):
    machine, task, _ = write_example(tmp_path / "files", False)
    sweep = tmp_path / "sweep"
    (sweep / "cases").mkdir(parents=True)
    (sweep / "study.json").write_text('{"sha256": "0"}')
    (sweep / "report.html").write_text("<p>the sweep's</p>")
    for force in ([], ["--force"]):
        refused = run("check", str(machine), str(task), "--out", str(sweep), *force)
        assert refused.returncode == 2 and "a sweep's results" in refused.stderr
    assert (sweep / "report.html").read_text() == "<p>the sweep's</p>"


def test_a_commands_folder_is_refused_to_a_sweep_before_any_case(checked):
    """The other way round: a sweep would replace the check's report.html with the study's."""
    machine, _, out = checked
    before = _tree(out)
    study = machine.parent / "study.yaml"
    refused = run("sweep", str(study), "--out", str(out))
    assert refused.returncode == 2, refused.stderr
    assert "holds the results of hydrotraj check (6s, report.html)" in refused.stderr
    assert "a sweep does not replace" in refused.stderr and "Traceback" not in refused.stderr
    assert _tree(out) == before
    assert not (out / "cases").exists()


def test_publishing_refuses_another_producer_when_it_publishes(tmp_path):
    """The check is made again under the folder's lock, with the inputs known."""
    out = tmp_path / "out"
    first = Producer("loadchart", (("machine", "a.yaml", "11"),))
    with publishing(out, first) as stage:
        (stage / "report.html").write_text("first")
    other = Producer("loadchart", (("machine", "b.yaml", "22"),))
    with pytest.raises(InputError) as err, publishing(out, other) as stage:
        (stage / "report.html").write_text("second")
    assert "of other inputs (a.yaml)" in err.value.problem
    assert (out / "report.html").read_text() == "first"
    assert [p.name for p in out.iterdir() if p.name.startswith(".hydrotraj-stage")] == []
    with publishing(out, other, force=True) as stage:
        (stage / "report.html").write_text("second")
    assert (out / "report.html").read_text() == "second"
