"""Provenance: each input file's recorded hash is ``sha256sum`` of the file that was parsed,
its size the file's, and the JSON written by ``check --out`` carries them."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from datetime import datetime
from pathlib import Path

import pytest

import hydrotraj
from hydrotraj.files import examples
from hydrotraj.files.build import load_case
from hydrotraj.files.provenance import (
    EXAMPLE_PREFIX,
    InputFile,
    provenance_document,
)
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store

DATA = Path(__file__).parent.parent / "data"


def sha256sum(path: Path) -> str:
    """The hash as the coreutils command prints it (its first field)."""
    result = subprocess.run(["sha256sum", str(path)], capture_output=True, text=True, check=True)
    return result.stdout.split()[0]


def _assert_traces(record: InputFile, path: Path, role: str) -> None:
    assert record.role == role
    assert record.path == str(path)
    assert record.sha256 == sha256sum(path)
    assert record.size_bytes == os.path.getsize(path)


@pytest.fixture
def example_files(tmp_path: Path) -> tuple[Path, Path]:
    machine, task, _ = examples.write_example(tmp_path / "crane")
    return machine, task


def test_each_file_read_is_recorded_with_sha256sum_and_size(
    example_files: tuple[Path, Path],
) -> None:
    machine, task = example_files
    case = load_case(machine, task)
    assert [f.role for f in case.inputs] == ["machine", "task"]
    _assert_traces(case.inputs[0], machine, "machine")
    _assert_traces(case.inputs[1], task, "task")


def test_the_path_is_recorded_as_given(
    example_files: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    machine, task = example_files
    monkeypatch.chdir(machine.parent.parent)
    case = load_case("crane/machine.yaml", "./crane/task.yaml")
    assert [f.path for f in case.inputs] == ["crane/machine.yaml", "./crane/task.yaml"]
    assert case.inputs[1].sha256 == sha256sum(task)


def test_the_hash_is_of_the_bytes_parsed_not_the_file_later(
    example_files: tuple[Path, Path],
) -> None:
    """Editing the file after it was read changes neither the case nor its record."""
    machine, task = example_files
    before = sha256sum(machine)
    case = load_case(machine, task)
    machine.write_text(machine.read_text().replace("bore: 100 mm", "bore: 125 mm"))
    assert sha256sum(machine) != before
    assert case.inputs[0].sha256 == before
    assert case.params.actuator("lift_cylinder").bore_m == pytest.approx(0.1)


def test_non_ascii_text_and_crlf_lines_hash_as_the_bytes_on_disk(
    example_files: tuple[Path, Path],
) -> None:
    """Decoding never changes what is hashed: a byte-order mark, CRLF line ends, ø."""
    machine, task = example_files
    text = machine.read_text().replace("name: Example", "name: Kran ø Example")
    machine.write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode("utf-8"))
    case = load_case(machine, task)
    assert case.plant.name.startswith("Kran ø")
    _assert_traces(case.inputs[0], machine, "machine")


def test_a_urdf_machine_records_the_urdf_too(tmp_path: Path) -> None:
    for name in ("loader_crane_urdf.yaml", "loader_crane.urdf", "base_task.yaml"):
        shutil.copy(DATA / name, tmp_path / name)
    machine, task = tmp_path / "loader_crane_urdf.yaml", tmp_path / "base_task.yaml"
    case = load_case(machine, task)
    assert [f.role for f in case.inputs] == ["machine", "urdf", "task"]
    _assert_traces(case.inputs[0], machine, "machine")
    _assert_traces(case.inputs[1], tmp_path / "loader_crane.urdf", "urdf")
    _assert_traces(case.inputs[2], task, "task")


def test_the_built_in_example_hashes_its_texts() -> None:
    case = load_case(None, None)
    machine, task = case.inputs
    assert machine.path == f"{EXAMPLE_PREFIX}machine.yaml"
    assert task.path == f"{EXAMPLE_PREFIX}task.yaml"
    for record, name in ((machine, "machine.yaml"), (task, "task.yaml")):
        text = examples.example_text(name).encode("utf-8")
        assert record.size_bytes == len(text)
    # The text is the package's file as shipped (and as `hydrotraj example --write` writes it).
    shipped = Path(hydrotraj.__file__).parent / "examples" / examples.EXAMPLE
    assert machine.sha256 == sha256sum(shipped / "machine.yaml")
    assert task.sha256 == sha256sum(shipped / "task.yaml")


def test_changed_cases_keep_their_inputs_and_note_the_changes(
    example_files: tuple[Path, Path],
) -> None:
    case = load_case(*example_files)
    changed = case.replace("actuators.lift_cylinder.bore", "125 mm").replace_many(
        {"pumps.main_pump.max_flow": "150 L/min", "load.mass": "900 kg"}
    )
    changed = changed.with_profile("quintic")
    assert changed.inputs == case.inputs
    document = provenance_document(changed, "2025-01-31T14:05:09Z")
    assert document["changes"] == [
        {"file": "machine", "change": "actuators.lift_cylinder.bore = '125 mm'"},
        {"file": "machine", "change": "pumps.main_pump.max_flow = '150 L/min'"},
        {"file": "task", "change": "load.mass = '900 kg'"},
        {"file": "task", "change": "profile = 'quintic'"},
    ]
    assert provenance_document(case)["changes"] == []


def test_the_document_has_version_date_and_every_input(example_files: tuple[Path, Path]) -> None:
    case = load_case(*example_files)
    document = provenance_document(case, "2025-01-31T14:05:09Z")
    assert document["hydrotraj_version"] == hydrotraj.__version__
    assert document["created"] == "2025-01-31T14:05:09Z"
    assert document["inputs"] == [
        {"role": f.role, "path": f.path, "sha256": f.sha256, "size_bytes": f.size_bytes}
        for f in case.inputs
    ]
    created = datetime.fromisoformat(provenance_document(case)["created"])
    assert created.utcoffset() is not None and created.utcoffset().total_seconds() == 0
    assert abs((datetime.now(created.tzinfo) - created).total_seconds()) < 60


def test_check_out_writes_the_provenance_with_the_files_hashes(tmp_path: Path) -> None:
    files = tmp_path / "files"
    hydrotraj_cli = [sys.executable, "-m", "hydrotraj"]
    written = subprocess.run(
        [*hydrotraj_cli, "example", "--write", str(files)], capture_output=True, timeout=120
    )
    assert written.returncode == 0, written.stderr
    machine, task, out = files / "machine.yaml", files / "task.yaml", tmp_path / "out"
    result = subprocess.run(
        [*hydrotraj_cli, "check", str(machine), str(task), "--duration", "10 s", "--out",
         str(out), "--json"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    expected = [
        {"role": "machine", "path": str(machine), "sha256": sha256sum(machine),
         "size_bytes": os.path.getsize(machine)},
        {"role": "task", "path": str(task), "sha256": sha256sum(task),
         "size_bytes": os.path.getsize(task)},
    ]  # fmt: skip
    verdict = json.loads((out / "10s" / "verdict.json").read_text())
    printed = json.loads(result.stdout)
    for document in (verdict["provenance"], printed["provenance"]):
        assert document["inputs"] == expected
        assert document["hydrotraj_version"] == hydrotraj.__version__
        assert document["changes"] == []
        datetime.fromisoformat(document["created"])


def test_the_study_marker_carries_the_provenance(tmp_path: Path) -> None:
    examples.write_example(tmp_path / "crane")
    study = load_study(tmp_path / "crane" / "study.yaml")
    store = Store(tmp_path / "out", study)
    store.write([{"case": 0, "feasible": True}])
    marker = json.loads((tmp_path / "out" / "study.json").read_text())
    assert marker["sha256"] == store.identity["sha256"]
    inputs = marker["provenance"]["inputs"]
    assert [f["role"] for f in inputs] == ["study", "machine", "task"]
    for record in inputs:
        assert record["sha256"] == sha256sum(Path(record["path"]))
    # The marker still identifies the study: the same store opens the folder again.
    Store(tmp_path / "out", study)


def test_a_change_is_recorded_with_its_value_and_a_no_change_not_at_all() -> None:
    case = load_case(None, None)
    assert case.with_profile(case.task.profile) is case
    changed = case.replace("load.com", [0.0, 0.0, 0.5]).with_profile(case.task.profile)
    assert changed.changes == (("task", "load.com = [0.0, 0.0, 0.5]"),)
