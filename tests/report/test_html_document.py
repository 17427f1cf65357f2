"""report.html as a document: its project fields, its statement of the model (the pump
model as each circuit type says it), its figures in groups with each title once, numbers to
the digits they mean, and the machine's views with the ground and the base."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hydrotraj import api
from hydrotraj.files.examples import write_example
from hydrotraj.physics.circuits.ideal import IdealCircuit
from hydrotraj.report.figures import figure_kinds

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> tuple[Path, str]:
    folder = tmp_path_factory.mktemp("doc")
    machine, task, _ = write_example(folder / "files")
    data = yaml.safe_load(task.read_text())
    data["project"] = {"title": "Pallet study", "author": "R. Hydraulic", "date": "2026-03-01"}
    task.write_text(yaml.safe_dump(data, sort_keys=False))
    out = folder / "out"
    done = subprocess.run(
        [*HYDROTRAJ, "check", str(machine), str(task), "--out", str(out), "-d", "6s",
         "--author", "A. Engineer"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return out, (out / "report.html").read_text(encoding="utf-8")


def test_project_fields_from_the_task_and_the_command_line(written):
    _, page = written
    assert "<title>Pallet study</title>" in page and "<h1>Pallet study</h1>" in page
    assert "<dd>A. Engineer</dd>" in page  # the command line's author over the task's
    assert "R. Hydraulic" not in page
    assert "<dd>2026-03-01</dd>" in page


def test_the_model_is_stated_with_each_circuits_own_words(written):
    _, page = written
    model = page[
        page.index('<section id="model">') : page.index(
            "</section>", page.index('<section id="model">')
        )
    ]
    assert "Rigid links" in model and "No friction" in model and "Ideal valves" in model
    assert IdealCircuit.model.split(":")[0] in model
    assert "main_pump, slew_pump (circuit type ideal)" in model


def test_figures_are_grouped_collapsed_each_title_once(written):
    _, page = written
    case = api.load_case(None, None)
    run = api.check(case, 6.0, shortest=False)
    groups = re.findall(r'<details class="figures"><summary>(.*?) · (\d+) figures?</summary>', page)
    assert [name.split(" (")[0] for name, _ in groups] == [
        "The machine", "The motion", "The actuators", "The pumps", "The energy of the cycle",
    ]  # fmt: skip
    assert sum(int(n) for _, n in groups) == len(figure_kinds(run))
    # The title is drawn in the figure and the alt says it: no caption repeats it.
    assert not re.search(r'</figcaption><img class="figure"', page)
    alts = re.findall(r'<img class="figure" alt="([^"]*)"', page)
    assert len(alts) == len(set(alts)) == len(figure_kinds(run))
    assert "open" not in re.findall(r"<details[^>]*>", page)[0]


def test_numbers_to_the_digits_they_mean(written):
    _, page = written
    assert "123.9583333" not in page and "0.3958333333" not in page
    assert not re.search(r"\d\.\d{7,}", page.split('<section id="inputs">')[1].split("sha256")[0])


def test_side_and_top_views_draw_the_ground_and_the_base():
    run = api.check(api.load_case(None, None), 6.0, shortest=False)
    side = run.plot("machine_side").axes[0]
    top = run.plot("machine_top").axes[0]
    assert {line.get_gid() for line in side.lines} >= {"ground", "base"}
    assert "base" in {line.get_gid() for line in top.lines}
    (ground,) = [line for line in side.lines if line.get_gid() == "ground"]
    assert set(ground.get_ydata()) == {0.0}
