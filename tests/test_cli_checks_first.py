"""Every check that needs no computation comes before any: a --write-* file whose folder is
missing, an --out that is a file, an --out entry that is the user's, a file or a link where
hydrotraj writes. Each is refused at once with exit 2; that it comes first is shown by an
input that also holds a mistake found only later (a bad task field, found when the case is
loaded; an unreachable path point, found by the checks' IK), which is not the one reported."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from hydrotraj.files import examples

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
BAD_FIELD = ("profile: cubic-via", "profile: cubic-vai")
"""A task mistake found when the case is loaded."""
UNREACHABLE = ("[3.8 m, 0.5 m, 2.4 m]", "[30 m, 0.5 m, 2.4 m]")
"""A task mistake found only by the checks' IK (after the case is loaded)."""


def _files(folder: Path, task_edit: tuple[str, str]) -> list[str]:
    examples.write_example(folder)
    task = folder / "task.yaml"
    text = task.read_text()
    assert task_edit[0] in text
    task.write_text(text.replace(*task_edit))
    return [str(folder / "machine.yaml"), str(task)]


def _refused(args: list[str], cwd: Path, words: list[str]) -> None:
    result = subprocess.run(
        [*HYDROTRAJ, *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and result.stderr.startswith("error:")
    for word in words:
        assert word in result.stderr, (word, result.stderr)
    assert "cubic-vai" not in result.stderr and "unreachable" not in result.stderr


def test_write_machine_into_a_missing_folder_is_refused_before_the_files(tmp_path: Path) -> None:
    files = _files(tmp_path, BAD_FIELD)
    args = ["size", *files, "--duration", "6 s", "--write-machine", "nodir/x.yaml"]
    _refused(args, tmp_path, ["nodir/x.yaml: --write-machine: its folder nodir does not exist"])
    assert not (tmp_path / "nodir").exists()


def test_write_task_into_a_missing_folder_or_onto_a_folder_is_refused_first(
    tmp_path: Path,
) -> None:
    files = _files(tmp_path, BAD_FIELD)
    base = ["optimize", *files, "--free-timing", "--write-task"]
    _refused([*base, "nodir/t.yaml"], tmp_path, ["--write-task: its folder nodir does not"])
    (tmp_path / "a-file").write_text("")
    _refused([*base, "a-file/t.yaml"], tmp_path, ["a-file is a file, not a folder"])
    (tmp_path / "t").mkdir()
    _refused([*base, "t", "--force"], tmp_path, ["t: --write-task: is a folder"])


@pytest.mark.parametrize("command", ["check", "optimize"])
def test_an_out_that_is_a_file_or_under_one_is_refused_before_the_files(
    tmp_path: Path, command: str
) -> None:
    files = _files(tmp_path, BAD_FIELD)
    (tmp_path / "a-file").write_text("mine")
    _refused([command, *files, "--out", "a-file"], tmp_path, ["--out: expected a folder"])
    _refused([command, *files, "--out", "a-file/out"], tmp_path, ["a-file is a file, not a folder"])
    assert (tmp_path / "a-file").read_text() == "mine"


@pytest.mark.parametrize(
    ("command", "entry", "make", "words"),
    [
        ("check", "6s", "file", ["6s: --out: a file that is not hydrotraj's", "its folder 6s"]),
        ("check", "6s", "link", ["6s: --out: is a symbolic link", "never writes through"]),
        ("check", "report.html", "folder", ["a folder that is not hydrotraj's"]),
        ("optimize", "time-optimal", "file", ["its folder time-optimal"]),
    ],
)
def test_an_out_entry_in_the_way_is_refused_before_any_run(
    tmp_path: Path, command: str, entry: str, make: str, words: list[str]
) -> None:
    """Before the IK runs (the path's unreachable point is not what is reported), and the
    entry in the way is left as it was (a link never followed)."""
    files = _files(tmp_path / "in", UNREACHABLE)
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    if make == "file":
        (out / entry).write_text("the user's")
    elif make == "link":
        (out / entry).symlink_to(elsewhere)
    else:
        (out / entry).mkdir()
    duration = ["--duration", "6 s"] if command == "check" else []
    _refused([command, *files, *duration, "--out", str(out)], tmp_path, words)
    assert sorted(p.name for p in out.iterdir()) == [entry]
    assert not list(elsewhere.iterdir())
    if make == "file":
        assert (out / entry).read_text() == "the user's"
