"""A study's results folder accepts only its own parts: the fingerprint of what decides the
rows (the input files' bytes, parameters, task, axes, --optimal), parts carrying it with
this study's columns and case numbers; anything else refused with its file named. No Dask
here: the rows are computed in this process by the function a Dask task runs."""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml

from hydrotraj.errors import InputError
from hydrotraj.files.build import case_from_dicts
from hydrotraj.files.examples import example_text, write_example
from hydrotraj.study.spec import Study, load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import evaluate_batch

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: task.load.mass
    grid: {from: 200 kg, to: 1600 kg, steps: 4}
  - path: task.duration
    values: [6 s, 10 s, 12 s]
batch: 4
"""


def _example(folder: Path, study: str = STUDY) -> Path:
    write_example(folder, True)
    (folder / "study.yaml").write_text(study)
    return folder / "study.yaml"


def _fill(store: Store, study: Study, numbers: range) -> list[Path]:
    """Parts of ``study``'s rows, ``study.batch`` cases each, as a sweep writes them."""
    numbers = list(numbers)
    parts = []
    for i in range(0, len(numbers), study.batch):
        batch = [(n, study.case_values(n)) for n in numbers[i : i + study.batch]]
        parts.append(store.write(evaluate_batch(study.case, study.axes, batch)))
    return parts


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> tuple[Study, Path]:
    """A study of 12 cases with every part written (3 parts of 4 cases)."""
    folder = tmp_path_factory.mktemp("results")
    study = load_study(_example(folder))
    _fill(Store(folder / "out", study), study, range(12))
    return study, folder / "out"


def _copy(results: tuple[Study, Path], tmp_path: Path) -> tuple[Study, Store]:
    study, out = results
    shutil.copytree(out, tmp_path / "out")
    return study, Store(tmp_path / "out", study)


def test_the_folder_gives_back_every_row_once(results) -> None:
    study, out = results
    frame = Store(out, study).frame()
    assert list(frame["case"]) == list(range(12))
    assert Store(out, study).done() == set(range(12))


def test_a_part_of_another_study_is_refused_with_its_name(results, tmp_path: Path) -> None:
    """Parts copied in from another study's cases/ were accepted as found done before."""
    _, store = _copy(results, tmp_path)
    other_study = load_study(_example(tmp_path / "other", STUDY.replace("steps: 4", "steps: 5")))
    other = Store(tmp_path / "other-out", other_study)
    (foreign,) = _fill(other, other_study, range(12, 16))
    planted = store.parts / "part-00000100.parquet"
    shutil.copy(foreign, planted)
    for read in (store.done, store.frame):
        with pytest.raises(InputError) as err:
            read()
        assert str(err.value).startswith(f"{planted}: belongs to another study (fingerprint")


def test_parts_without_their_study_json_are_refused(results, tmp_path: Path) -> None:
    study, out = results
    (tmp_path / "new" / "cases").mkdir(parents=True)
    for part in (out / "cases").glob("part-*"):
        shutil.copy(part, tmp_path / "new" / "cases")
    with pytest.raises(InputError, match=r"study\.json is missing"):
        Store(tmp_path / "new", study).done()


def _table(study: Study, numbers: list[int]) -> pa.Table:
    batch = [(n, study.case_values(n % study.count)) for n in numbers]
    rows = evaluate_batch(study.case, study.axes, batch)
    for row, n in zip(rows, numbers, strict=True):
        row["case"] = n
    return pa.Table.from_pylist(rows)


def _with_fingerprint(table: pa.Table, store: Store) -> pa.Table:
    return table.replace_schema_metadata(store.schema.metadata)


@pytest.mark.parametrize(
    ("plant", "problem"),
    [
        ("no metadata", "has no study fingerprint in its metadata"),
        ("case 9999", "holds case 9999, which this study of 12 cases does not have"),
        ("only a case column", "does not have this study's columns (found case; expected"),
        ("a repeated case", "holds case 5 again"),
        ("flipped verdicts of case 9999", "holds case 9999"),
        ("a stray file", "is not a part of a sweep"),
        ("a link", "is a symbolic link"),
        ("damaged", "is damaged"),
    ],
)
def test_anything_else_in_cases_is_refused_with_its_file_named(
    results, tmp_path: Path, plant: str, problem: str
) -> None:
    study, store = _copy(results, tmp_path)
    target = store.parts / "part-00000200.parquet"
    if plant == "no metadata":
        pq.write_table(_table(study, [0]).replace_schema_metadata(None), target)
    elif plant == "case 9999":
        pq.write_table(_with_fingerprint(_table(study, [9999]), store), target)
    elif plant == "only a case column":
        pq.write_table(_with_fingerprint(pa.table({"case": [100]}), store), target)
    elif plant == "a repeated case":
        pq.write_table(_with_fingerprint(_table(study, [5]), store), target)
    elif plant == "flipped verdicts of case 9999":
        table = _table(study, [9999, 1]).to_pylist()
        for row in table:
            row["feasible"] = not row["feasible"]
        pq.write_table(_with_fingerprint(pa.Table.from_pylist(table), store), target)
    elif plant == "a stray file":
        target = store.parts / "notes.txt"
        target.write_text("mine")
    elif plant == "a link":
        target.symlink_to(next(store.parts.glob("part-*")))
    else:
        target.write_bytes(b"PAR1 not really")
    for read in (store.done, store.frame):
        with pytest.raises(InputError) as err:
            read()
        assert str(err.value).startswith(f"{target}: ")
        assert problem in str(err.value)


def test_a_part_with_only_a_case_column_is_an_error_paragraph_on_the_command_line(
    results, tmp_path: Path
) -> None:
    _, store = _copy(results, tmp_path)
    _example(tmp_path)
    bad = store.parts / "part-00000300.parquet"
    pq.write_table(_with_fingerprint(pa.table({"case": [100]}), store), bad)
    result = subprocess.run(
        [*HYDROTRAJ, "sweep", str(tmp_path / "study.yaml"), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert str(bad) in result.stderr and "this study's columns" in result.stderr


@pytest.mark.parametrize(
    "content", [b"[1,2]", b"{not json", b'{"sha256": 5, "decides": {}}', b"\xff\xfe\x00"]
)
def test_a_corrupt_study_json_is_an_error_paragraph(
    results, tmp_path: Path, content: bytes
) -> None:
    study, _ = _copy(results, tmp_path)
    marker = tmp_path / "out" / "study.json"
    marker.write_bytes(content)
    with pytest.raises(InputError) as err:
        Store(tmp_path / "out", study)
    assert str(err.value).startswith(f"{marker}: is not a study fingerprint hydrotraj wrote")
    if content == b"[1,2]":
        _example(tmp_path)
        result = subprocess.run(
            [*HYDROTRAJ, "sweep", str(tmp_path / "study.yaml"), "--out", str(tmp_path / "out")],
            capture_output=True,
            text=True,
        )
        assert result.returncode == 2 and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1


def test_a_planted_cases_link_is_refused_and_its_target_untouched(tmp_path: Path) -> None:
    study_file = _example(tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "cases").symlink_to(elsewhere)
    result = subprocess.run(
        [*HYDROTRAJ, "sweep", str(study_file), "--out", str(tmp_path / "out"), "--workers", "1"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "cases: is a symbolic link" in result.stderr
    assert not list(elsewhere.iterdir())


def test_a_file_where_cases_must_be_is_refused_when_the_folder_is_opened(
    tmp_path: Path,
) -> None:
    """Before any case is computed (the store is opened before the cluster starts)."""
    study = load_study(_example(tmp_path))
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "cases").write_text("not a folder")
    with pytest.raises(InputError, match="is a file where the sweep's folder of parts"):
        Store(tmp_path / "out", study)


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o027, 0o640)])
def test_parts_get_the_mode_of_any_output_file(tmp_path: Path, umask: int, mode: int) -> None:
    study = load_study(_example(tmp_path))
    old = os.umask(umask)
    try:
        (part,) = _fill(Store(tmp_path / "out", study), study, range(4))
        reference = tmp_path / "out" / "reference.txt"
        reference.write_text("")
    finally:
        os.umask(old)
    assert stat.S_IMODE(part.stat().st_mode) == mode
    assert stat.S_IMODE((tmp_path / "out" / "study.json").stat().st_mode) == mode
    assert stat.S_IMODE(reference.stat().st_mode) == mode


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("mass: 400 kg", "mass: 900 kg"),  # the boom's mass
        ("gravity: 9.81 m/s^2", "gravity: 1.62 m/s^2"),
        ("limits: [-10 deg, 85 deg]", "limits: [-10 deg, 85 deg]\n      max_speed: 20 deg/s"),
    ],
)
def test_a_changed_machine_file_is_refused_on_resume_naming_it(
    tmp_path: Path, old: str, new: str
) -> None:
    """The fingerprint hashed the plant's layout, not what the files said: a resume mixed
    two machines."""
    study_file = _example(tmp_path)
    study = load_study(study_file)
    _fill(Store(tmp_path / "out", study), study, range(4))
    machine = tmp_path / "machine.yaml"
    before = _sha(machine)
    text = machine.read_text()
    assert text.count(old) == 1
    machine.write_text(text.replace(old, new))
    changed = load_study(study_file)
    fingerprints = {Store(tmp_path / "o", s).identity["sha256"] for s in (study, changed)}
    assert len(fingerprints) == 2
    with pytest.raises(InputError) as err:
        Store(tmp_path / "out", changed)
    assert str(err.value) == (
        f"{tmp_path / 'out'}: --out: holds the results of another study: machine.yaml changed "
        f"since these results (sha256 {before[:8]}… → {_sha(machine)[:8]}…); choose another "
        "folder, or remove it to start again"
    )


def test_what_changes_no_row_keeps_the_fingerprint_and_optimal_changes_it(
    tmp_path: Path,
) -> None:
    study_file = _example(tmp_path)
    study = load_study(study_file)
    store = Store(tmp_path / "out", study)
    _fill(store, study, range(4))
    # Another batch size, comments, the files elsewhere: the same rows, the same study.
    study_file.write_text("# resumed\n" + STUDY.replace("batch: 4", "batch: 7"))
    moved = tmp_path / "moved"
    write_example(moved)
    (moved / "study.yaml").write_text(STUDY)
    for same in (load_study(study_file), load_study(moved / "study.yaml")):
        assert Store(tmp_path / "out", same).done() == {0, 1, 2, 3}
    with pytest.raises(InputError, match="computed without --optimal"):
        Store(tmp_path / "out", study, optimal=True)
    axes = STUDY.replace("values: [6 s, 10 s, 12 s]", "values: [6 s, 10 s, 13 s]")
    study_file.write_text(axes)
    with pytest.raises(InputError, match="another study: the axes differ"):
        Store(tmp_path / "out", load_study(study_file))


def test_a_study_from_python_dicts_is_fingerprinted_by_its_numbers(tmp_path: Path) -> None:
    """No files to hash: the plant's own numbers (gravity, a link's mass) decide."""
    study_file = _example(tmp_path)
    base = load_study(study_file)
    machine = yaml.safe_load(example_text("machine.yaml"))
    task = yaml.safe_load(example_text("task.yaml"))

    def fingerprint(edit) -> str:
        edit(machine)
        study = Study(case_from_dicts(machine, task), base.axes, base.batch, "<study>")
        return Store(tmp_path / "x", study).identity["sha256"]

    first = fingerprint(lambda m: None)
    assert fingerprint(lambda m: None) == first
    lighter = fingerprint(lambda m: m.update(gravity="1.62 m/s^2"))
    heavier = fingerprint(lambda m: m["dh"]["joints"][1]["body"].update(mass="900 kg"))
    assert len({first, lighter, heavier}) == 3
