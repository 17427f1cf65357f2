"""The --out folder is published all at once: killed at any step, a run leaves the old
complete result or the new one; files hydrotraj did not write are kept; runs do not race."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hydrotraj.report.publish import MANIFEST, PAUSE_ENV, publishing

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def _write(out: Path, *durations: str, pause: str | None = None) -> subprocess.Popen[str]:
    args = [arg for d in durations for arg in ("-d", d)]
    env = {**os.environ, **({PAUSE_ENV: pause} if pause else {})}
    return subprocess.Popen(
        [*HYDROTRAJ, "demo", *args, "--out", str(out), "--no-figures", "--json"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def _killed_at(out: Path, pause: str, *durations: str) -> None:
    """Start a run, wait until it pauses at ``pause``, and SIGKILL it there."""
    process = _write(out, *durations, pause=pause)
    assert process.stderr is not None
    line = process.stderr.readline()
    assert line.strip() == f"paused at {pause}", line
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)


def _staging_left(out: Path) -> list[str]:
    return [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.hydrotraj-")]


@pytest.fixture
def first(tmp_path: Path) -> tuple[Path, dict[str, bytes]]:
    """A complete result of 10 s, with a user's notes beside it and inside its run folder."""
    out = tmp_path / "out"
    assert _write(out, "10 s").wait(timeout=120) == 0
    (out / "notes.txt").write_text("mine")
    (out / "10s" / "my-sketch.txt").write_text("also mine")
    return out, _snapshot(out)


@pytest.mark.parametrize("pause", ["staged", "carried"])
def test_killed_before_the_exchange_the_old_result_stands(first, pause: str) -> None:
    out, before = first
    _killed_at(out, pause, "6 s", "10 s")
    assert _snapshot(out) == before
    assert _staging_left(out)  # the dead run's staging, until the next run removes it
    assert _write(out, "6 s").wait(timeout=120) == 0
    assert not _staging_left(out)


def test_killed_after_the_exchange_the_new_result_is_complete(first) -> None:
    out, before = first
    _killed_at(out, "swapped", "6 s", "10 s")
    after = _snapshot(out)
    assert after["notes.txt"] == b"mine" and after["10s/my-sketch.txt"] == b"also mine"
    for run in ("6s", "10s"):
        assert {f"{run}/timeseries.csv", f"{run}/verdict.json"} <= set(after)
    assert after["10s/timeseries.csv"] == before["10s/timeseries.csv"]  # same numbers again
    assert b"T = 6 s" in after["report.html"]


def test_a_rerun_keeps_the_users_files_and_lists_only_its_own(first) -> None:
    out, _ = first
    assert _write(out, "6 s", "10 s").wait(timeout=120) == 0
    after = _snapshot(out)
    assert after["notes.txt"] == b"mine" and after["10s/my-sketch.txt"] == b"also mine"
    manifest = after[MANIFEST].decode()
    assert "notes.txt" not in manifest and "my-sketch" not in manifest
    assert "6s/timeseries.csv" in manifest and "report.html" in manifest
    assert not _staging_left(out)


def test_two_runs_on_one_folder_both_publish_completely(tmp_path: Path) -> None:
    out = tmp_path / "out"
    runs = [_write(out, "6 s"), _write(out, "10 s")]
    assert [p.wait(timeout=180) for p in runs] == [0, 0]
    files = _snapshot(out)
    assert {"6s/timeseries.csv", "10s/timeseries.csv", "report.html"} <= set(files)
    assert not _staging_left(out)


def test_an_error_while_staging_changes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("keep")
    with pytest.raises(RuntimeError), publishing(out) as stage:
        (stage / "half.csv").write_text("1,2")
        raise RuntimeError("disk full")
    assert _snapshot(out) == {"keep.txt": b"keep"}
    assert not _staging_left(out)


def test_a_file_in_place_of_the_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "out").write_text("a file")
    with pytest.raises(NotADirectoryError), publishing(tmp_path / "out"):
        pass
    assert (tmp_path / "out").read_text() == "a file"
