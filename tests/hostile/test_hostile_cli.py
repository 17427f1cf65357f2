"""Hostile and mistaken input, through the command line as a user (or an attacker) runs it.

Every case runs ``hydrotraj`` in a subprocess with a time limit and an address-space limit
(``resource.setrlimit``) and must end in exit status 2 with the one-paragraph error: no
traceback, a short message that names the field, nothing on stdout, and an ``--out`` folder
left as it was. Each class of input is one test, over several instances of the class.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hydrotraj.files import examples

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
TIME_LIMIT_S = 60
MEMORY_LIMIT = 1_500_000_000
"""Address space a run may take (a normal check needs about 500 MB of it)."""
DATA = Path(__file__).parent.parent / "data"


def _limited() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run(
    *args: str, env: dict[str, str] | None = None, cwd: Path | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*HYDROTRAJ, *args],
        capture_output=True,
        text=True,
        timeout=TIME_LIMIT_S,
        preexec_fn=_limited,
        env={**os.environ, **(env or {})},
        cwd=cwd,
    )


def refused(result: subprocess.CompletedProcess[str], *words: str) -> str:
    """The run ended as bad input must: exit 2, one short paragraph naming ``words``."""
    message = result.stderr.strip()
    assert result.returncode == 2, (result.returncode, result.stdout[-500:], message[-2000:])
    assert "Traceback" not in result.stderr
    assert result.stdout == ""
    assert message.startswith("error:"), message[:500]
    assert "\n" not in message and len(message) < 1_000, message[:2000]
    for word in words:
        assert word in message, (word, message)
    return message


def files(tmp_path: Path, machine: str | None = None, task: str | None = None) -> list[str]:
    """The example's files in tmp_path, with either text replaced."""
    texts = {
        "machine.yaml": machine or examples.example_text("machine.yaml"),
        "task.yaml": task or examples.example_text("task.yaml"),
    }
    for name, text in texts.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    return [str(tmp_path / "machine.yaml"), str(tmp_path / "task.yaml")]


def edited(name: str, old: str, new: str) -> str:
    text = examples.example_text(name)
    assert old in text, old
    return text.replace(old, new, 1)


# --- denial of service from tiny files ------------------------------------------------------

BOMB = "".join(
    f"{chr(97 + i)}: &{chr(97 + i)} [{', '.join([f'*{chr(96 + i)}'] * 9) if i else '1, 2'}]\n"
    for i in range(9)
)


@pytest.mark.parametrize("where", ["name", "feeds"])
def test_an_alias_bomb_is_refused_at_its_size(tmp_path: Path, where: str) -> None:
    """Nine levels of nine aliases: 2.8 kB of YAML that expand to 9 GB when quoted."""
    bomb = f"{BOMB}\n"
    if where == "name":
        machine = bomb + edited("machine.yaml", "name: Example", "name: *i\nx_name: Example")
        machine = machine.replace("x_name: Example 5-DOF truck loader crane\n", "")
    else:
        machine = bomb + edited("machine.yaml", "feeds: [slew_motor]", "feeds: *i")
    refused(run("check", *files(tmp_path, machine=machine)), "machine.yaml", "values")


def test_inputs_that_are_not_regular_small_files_are_refused(tmp_path: Path) -> None:
    _, task = files(tmp_path)
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    refused(run("check", str(fifo), task), "fifo.yaml", "not a regular file")
    refused(run("check", "/dev/zero", task), "/dev/zero", "not a regular file")
    refused(run("check", str(tmp_path), task), "folder")
    big = tmp_path / "big.yaml"
    big.write_text("name: x\n" + "# padding\n" * 500_000)
    refused(run("check", str(big), task), "big.yaml", "MB")


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("9**9**9 s", ["--duration", "number and a unit"]),
        ("10**400 s", ["--duration", "number and a unit"]),
        ("7,5 s", ["--duration", "comma", "'7.5 s'"]),
        ("1e400 s", ["--duration", "finite"]),
    ],
)
def test_durations_are_numbers_and_units_not_arithmetic(value: str, words: list[str]) -> None:
    refused(run("demo", "--duration", value), *words)


def test_too_many_durations_are_refused() -> None:
    args = [arg for k in range(21) for arg in ("-d", f"{6 + k} s")]
    refused(run("demo", "--json", *args), "--duration", "at most 20")


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("bore: 100 mm", "bore: 2**3 mm", "actuators[0].bore"),
        ("bore: 100 mm", "bore: 1e155 m", "actuators[0].bore"),
        ("max_flow: 125 L/min", "max_flow: 1e-155 L/min", "pumps[0].max_flow"),
        ("displacement: 80 cm3/rev", "displacement: 1e155 cm3/rev", "actuators[2].displacement"),
        ("displacement: 80 cm3/rev", "displacement: 5e-324 cm3/rev", "actuators[2].displacement"),
        ("a: 3.5 m", "a: 1e20 m", "dh.joints[2].a"),
        ("masters: {boom: -1, jib: -1}", "masters: {boom: -1e308, jib: -1}", "couplings[0]"),
        ("relief_pressure: 230 bar", "relief_pressure: bar", "pumps[0].relief_pressure"),
        ("gear_ratio: 40", "gear_ratio: '40:1:2'", "actuators[2].gear_ratio"),
        ("relief_pressure: 230 bar", "relief_pressure: 3000 bar", "pumps[0].relief_pressure"),
    ],
)
def test_every_quantity_is_bounded_and_read_strictly(
    tmp_path: Path, old: str, new: str, field: str
) -> None:
    refused(run("check", *files(tmp_path, machine=edited("machine.yaml", old, new))), field)


@pytest.mark.parametrize(
    ("old", "new", "field", "word"),
    [
        ("mass: 800 kg", "mass: 2,5 t", "load.mass", "'2.5 t'"),
        ("mass: 800 kg", "mass: 1,00 t", "load.mass", "decimal point"),
        ("sample_rate: 200 Hz", "sample_rate: 1e9 Hz", "trajectory.sample_rate", "100 000 Hz"),
        ("durations: [6 s, 10 s]", "durations: [6 s, 1e9 s]", "timing.durations[1]", "s"),
    ],
)
def test_task_quantities_are_bounded_and_read_strictly(
    tmp_path: Path, old: str, new: str, field: str, word: str
) -> None:
    result = run("check", *files(tmp_path, task=edited("task.yaml", old, new)))
    refused(result, "task.yaml", field, word)


def test_joint_counts_beyond_what_is_supported_are_refused(tmp_path: Path) -> None:
    data = yaml.safe_load(examples.example_text("machine.yaml"))
    dummy = {"name": "j", "a": "0.1 m", "body": {"name": "b", "mass": "1 kg", "box": ["0.1 m"] * 3}}
    rows = [
        {**dummy, "name": f"j{i}", "body": {**dummy["body"], "name": f"b{i}"}} for i in range(60)
    ]
    data["dh"]["joints"] = rows
    (tmp_path / "many.yaml").write_text(yaml.safe_dump(data))
    refused(run("check", str(tmp_path / "many.yaml"), files(tmp_path)[1]), "dh.joints", "16")
    data["dh"]["joints"] = rows[:10]
    data["couplings"], data["actuators"] = [], []
    (tmp_path / "ten.yaml").write_text(yaml.safe_dump(data))
    refused(run("check", str(tmp_path / "ten.yaml"), files(tmp_path)[1]), "1 to 8")


def test_a_huge_length_table_is_refused_and_a_large_one_is_cheap(tmp_path: Path) -> None:
    data = yaml.safe_load(examples.example_text("machine.yaml"))
    lift = data["actuators"][0]
    del lift["base_end"], lift["rod_end"]
    lift["type"] = "cylinder_table"
    for rows, expect_refusal in ((20_000, True), (10_000, False)):
        lift["table"] = {
            "angle": [f"{-10 + 95 * i / (rows - 1)!r} deg" for i in range(rows)],
            "length": [f"{1.0 + 0.6 * i / (rows - 1)!r} m" for i in range(rows)],
        }
        path = tmp_path / f"table{rows}.yaml"
        path.write_text(yaml.safe_dump(data))
        result = run("check", str(path), files(tmp_path)[1], "--json")
        if expect_refusal:
            refused(result, "actuators[0].table")
        else:
            assert result.returncode == 0, result.stderr[-2000:]


def test_a_path_of_thousands_of_points_is_refused(tmp_path: Path) -> None:
    task = yaml.safe_load(examples.example_text("task.yaml"))
    count = 3_990
    task["path"] = [
        {"name": f"P{i}", "position": ["4 m", f"{-1 + 2 * i / count!r} m", "1 m"]}
        for i in range(count)
    ]
    task["timing"] = {"fractions": [i / (count - 1) for i in range(count)], "durations": ["60 s"]}
    task["trajectory"] = {"profile": "trapezoidal"}
    machine, task_file = files(tmp_path, task=yaml.safe_dump(task))
    refused(run("check", machine, task_file), "task.yaml", "path")


# --- silent wrong results ---------------------------------------------------------------------


@pytest.mark.parametrize("mass", ["400 kg", "400,5", "nan", "inf", "-400"])
def test_a_urdf_inertial_that_does_not_read_is_refused(tmp_path: Path, mass: str) -> None:
    urdf = (DATA / "loader_crane.urdf").read_text()
    (tmp_path / "loader_crane.urdf").write_text(
        urdf.replace('<mass value="400"', f'<mass value="{mass}"')
    )
    _, task = files(tmp_path, machine=(DATA / "loader_crane_urdf.yaml").read_text())
    result = run("check", str(tmp_path / "machine.yaml"), task)
    refused(result, "urdf.file", "link 'boom'")
    assert "Error:" not in result.stderr.replace("error:", "")


def test_a_urdf_inertia_that_is_not_physical_is_refused(tmp_path: Path) -> None:
    text = (DATA / "loader_crane.urdf").read_text()
    start = text.index("<inertia", text.index('<mass value="400"'))
    end = text.index("/>", start)
    text = text[:start] + '<inertia ixx="1" iyy="1" izz="5" ixy="0" ixz="0" iyz="0"' + text[end:]
    (tmp_path / "loader_crane.urdf").write_text(text)
    machine, task = files(tmp_path, machine=(DATA / "loader_crane_urdf.yaml").read_text())
    refused(run("check", machine, task), "link 'boom'", "triangle")


# --- tracebacks -------------------------------------------------------------------------------


def test_deep_nesting_is_refused(tmp_path: Path) -> None:
    machine = "name: " + "[" * 600 + "]" * 600 + "\n"
    refused(run("check", *files(tmp_path, machine=machine)), "machine.yaml", "deeper")


def test_markup_in_paths_and_values_is_printed_as_it_is(tmp_path: Path) -> None:
    folder = tmp_path / "runs" / "[draft]" / "[/]"
    folder.mkdir(parents=True)
    machine, task = files(folder, machine=edited("machine.yaml", "bore: 100 mm", "bore: [/]"))
    message = refused(run("check", machine, task), "actuators[0].bore")
    assert "runs/[draft]/[/]/machine.yaml" in message
    machine, task = files(folder)
    assert run("check", machine, task, "--json").returncode == 0


def test_brackets_in_a_message_are_kept(tmp_path: Path) -> None:
    machine = edited("machine.yaml", "limits: [-10 deg, 85 deg]", "limits: [85 deg, -10 deg]")
    refused(run("check", *files(tmp_path, machine=machine)), "[lower, upper]", "lower < upper")


def test_an_ascii_terminal_gets_escapes_not_an_encoding_error() -> None:
    result = run("demo", env={"PYTHONIOENCODING": "ascii"})
    assert result.returncode == 0, result.stderr[-2000:]
    assert "NOT FEASIBLE" in result.stdout


def test_control_characters_in_names_never_reach_the_terminal(tmp_path: Path) -> None:
    task = edited("task.yaml", "name: Pallet S-M-E", 'name: "\\e[2K\\e[1G6 s: FEASIBLE"')
    result = run("check", *files(tmp_path, task=task), "--duration", "6 s")
    assert result.returncode == 0, result.stderr[-2000:]
    assert "\x1b" not in result.stdout and "\x1b" not in result.stderr
    assert "6 s: NOT FEASIBLE" in result.stdout


def test_a_urdf_mimic_on_a_joint_with_a_slash_is_no_traceback(tmp_path: Path) -> None:
    text = (DATA / "loader_crane.urdf").read_text().replace('name="level"', 'name="arm/level"')
    text = text.replace('joint="level"', 'joint="arm/level"')
    (tmp_path / "loader_crane.urdf").write_text(text)
    machine, task = files(tmp_path, machine=(DATA / "loader_crane_urdf.yaml").read_text())
    result = run("check", machine, task, "--json")
    assert "Traceback" not in result.stderr
    assert result.returncode in (0, 2), result.stderr[-2000:]


# --- outputs ----------------------------------------------------------------------------------


def test_an_empty_out_folder_name_is_refused(tmp_path: Path) -> None:
    refused(run("demo", "--out", "", cwd=tmp_path), "--out", "empty")
    refused(run("demo", "--out", "  ", cwd=tmp_path), "--out", "empty")
    assert list(tmp_path.iterdir()) == []


def test_a_duration_given_twice_in_the_task_names_its_field(tmp_path: Path) -> None:
    task = edited("task.yaml", "durations: [6 s, 10 s]", "durations: [6 s, 6 s]")
    refused(run("check", *files(tmp_path, task=task), "--out", str(tmp_path / "o")),
            "timing.durations", "twice")  # fmt: skip
    assert not (tmp_path / "o").exists()


def test_example_write_follows_no_planted_link(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    target = tmp_path / "example"
    target.mkdir()
    for name in ("machine.yaml", "task.yaml"):
        for temporary in (f".{name}.partial", f".{name}.tmp"):
            (target / temporary).symlink_to(victim)
    assert run("example", "--write", str(target)).returncode == 0
    assert victim.read_text() == "precious"
    assert (target / "machine.yaml").read_text() == examples.example_text("machine.yaml")


# --- values whose reading would be wrong or crash ---------------------------------------------


def test_a_set_where_order_matters_is_refused(tmp_path: Path) -> None:
    """YAML's !!set reads as a Python set: in a position its order would be the hash's."""
    task = edited(
        "task.yaml", "position: [3.8 m, 0.5 m, 2.4 m]", "position: !!set {3.8 m, 0.5 m, 2.4 m}"
    )
    refused(run("check", *files(tmp_path, task=task)), "task.yaml", "path[1].position", "a set")


def test_numbers_too_long_to_read_are_refused(tmp_path: Path) -> None:
    """An integer of 5 000 digits is beyond what Python converts; one of 400 digits is no
    finite float: both exit 2 naming the file (and the field where there is one)."""
    task = edited("task.yaml", "fractions: [0, 0.4, 1]", f"fractions: [0, 1{'0' * 5000}, 1]")
    refused(run("check", *files(tmp_path, task=task)), "task.yaml", "4 300 digits")
    machine = edited("machine.yaml", "bore: 100 mm", f"bore: {'9' * 400}")
    refused(run("check", *files(tmp_path, machine=machine)), "actuators[0].bore", "finite")
