"""The --out folder keeps what is not hydrotraj's exactly: the folder itself (inode, mode,
setgid), the user's files, empty folders, FIFOs, sockets and links with their modes, also
inside a run folder. Killed at any step, each of hydrotraj's entries is old or new, whole;
the manifest says "complete" only when the publish is, and the next run finishes it."""

from __future__ import annotations

import json
import os
import signal
import socket
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from hydrotraj.errors import InputError
from hydrotraj.report.publish import (
    MANIFEST,
    NO_EXCHANGE_ENV,
    PAUSE_ENV,
    STAGE_PREFIX,
    publishing,
    read_manifest,
)

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
USERS = ("notes.txt", "empty", "private", "fifo", "sock", "link", "10s/my-sketch.txt",
         "10s/drafts", "10s/drafts/idea.txt", "10s/pipe")  # fmt: skip
"""The user's entries the fixture makes, beside and inside hydrotraj's."""


def _write(
    out: Path, *durations: str, pause: str | None = None, no_exchange: bool = False
) -> subprocess.Popen[str]:
    args = [arg for d in durations for arg in ("-d", d)]
    env = {**os.environ}
    env.pop(PAUSE_ENV, None)
    env.pop(NO_EXCHANGE_ENV, None)
    if pause:
        env[PAUSE_ENV] = pause
    if no_exchange:
        env[NO_EXCHANGE_ENV] = "1"
    return subprocess.Popen(
        [*HYDROTRAJ, "demo", *args, "--out", str(out), "--no-figures", "--json"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def _killed_at(out: Path, pause: str, *durations: str, no_exchange: bool = False) -> None:
    """Start a run, wait until it pauses at ``pause``, and SIGKILL it there."""
    process = _write(out, *durations, pause=pause, no_exchange=no_exchange)
    assert process.stderr is not None
    line = process.stderr.readline()
    assert line.strip() == f"paused at {pause}", line + process.stderr.read()
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)


def _entry(path: Path) -> tuple:
    """What the user sees of an entry: its kind, mode, inode and content."""
    info = os.lstat(path)
    kind = stat.S_IFMT(info.st_mode)
    content = path.read_bytes() if stat.S_ISREG(info.st_mode) else None
    if stat.S_ISLNK(info.st_mode):
        content = os.readlink(path).encode()
    return kind, stat.S_IMODE(info.st_mode), info.st_ino, content


def _users(out: Path) -> dict[str, tuple]:
    return {name: _entry(out / name) for name in USERS}


def _files(out: Path) -> dict[str, bytes]:
    """Every regular file's bytes, the stages aside."""
    return {
        str(p.relative_to(out)): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and not p.is_symlink() and STAGE_PREFIX not in str(p)
    }


def _stages(out: Path) -> list[str]:
    return [p.name for p in out.iterdir() if p.name.startswith(STAGE_PREFIX)]


def _complete(out: Path) -> bool:
    return read_manifest(out)["state"] == "complete"


def _runs_whole(out: Path, runs: tuple[str, ...]) -> None:
    for run in runs:
        names = {p.name for p in (out / run).iterdir()}
        assert {"timeseries.csv", "verdict.json"} <= names, (run, names)


@pytest.fixture
def first(tmp_path: Path) -> Path:
    """A complete result of 10 s in a private setgid folder, with the user's notes, an
    empty folder, a 700 folder, a FIFO, a socket and a link beside it, and a sketch, a
    folder and a FIFO inside its run folder."""
    out = tmp_path / "out"
    out.mkdir()
    out.chmod(0o2750)
    assert _write(out, "10 s").wait(timeout=120) == 0
    (out / "notes.txt").write_text("mine")
    (out / "notes.txt").chmod(0o600)
    (out / "empty").mkdir()
    (out / "private").mkdir()
    (out / "private").chmod(0o700)
    os.mkfifo(out / "fifo")
    bound = socket.socket(socket.AF_UNIX)
    bound.bind(str(out / "sock"))
    bound.close()
    (out / "link").symlink_to("../elsewhere")
    (out / "10s" / "my-sketch.txt").write_text("also mine")
    (out / "10s" / "drafts").mkdir()
    (out / "10s" / "drafts" / "idea.txt").write_text("an idea")
    os.mkfifo(out / "10s" / "pipe")
    return out


def test_a_rerun_keeps_the_folder_and_everything_of_the_users(first: Path) -> None:
    before, folder = _users(first), _entry(first)
    assert _write(first, "6 s", "10 s").wait(timeout=120) == 0
    assert _entry(first) == folder  # the same inode, mode 2750 (setgid kept)
    assert stat.S_IMODE(os.lstat(first).st_mode) == 0o2750
    assert _users(first) == before
    _runs_whole(first, ("6s", "10s"))
    manifest = read_manifest(first)
    assert manifest["state"] == "complete"
    assert "6s/timeseries.csv" in manifest["files"] and "report.html" in manifest["files"]
    assert not any(name in f for f in manifest["files"] for name in ("notes", "sketch", "pipe"))
    assert not _stages(first)


def test_out_dot_keeps_the_shell_in_its_folder(first: Path) -> None:
    """``--out .``: the working folder is the same folder afterwards (not a deleted one)."""
    inode = os.stat(first).st_ino
    result = subprocess.run(
        [*HYDROTRAJ, "demo", "-d", "6 s", "--out", ".", "--no-figures", "--json"],
        capture_output=True, text=True, cwd=first, timeout=120,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert os.stat(first).st_ino == inode and (first / "6s" / "verdict.json").is_file()


@pytest.mark.parametrize("pause", ["staged", "journaled"])
def test_killed_before_any_swap_every_entry_is_old(first: Path, pause: str) -> None:
    before, files = _users(first), _files(first)
    old_run = os.lstat(first / "10s").st_ino
    _killed_at(first, pause, "6 s", "10 s")
    assert _users(first) == before
    assert {k: v for k, v in _files(first).items() if k != MANIFEST} == {
        k: v for k, v in files.items() if k != MANIFEST
    }
    assert os.lstat(first / "10s").st_ino == old_run and not (first / "6s").exists()
    assert _stages(first)  # the dead run's stage, until the next run
    assert _complete(first) == (pause == "staged")  # journaled: "publishing"
    assert _write(first, "6 s").wait(timeout=120) == 0
    assert not _stages(first) and _complete(first)
    assert _users(first) == before
    _runs_whole(first, ("6s", "10s"))
    # The journaled publish was finished (rolled forward) before the new one: its 10 s.
    assert (os.lstat(first / "10s").st_ino != old_run) == (pause == "journaled")


def test_killed_between_two_entries_each_is_old_or_new_and_the_next_run_finishes(
    first: Path,
) -> None:
    before = _users(first)
    old_run = os.lstat(first / "10s").st_ino
    old_report = (first / "report.html").read_bytes()
    _killed_at(first, "exchanged", "6 s", "10 s")  # entries in order: 10s, 6s, report.html
    assert not _complete(first)  # a reader can tell: the manifest says "publishing"
    assert os.lstat(first / "10s").st_ino != old_run  # new, whole, with the user's in it
    _runs_whole(first, ("10s",))
    assert _users(first) == before
    assert not (first / "6s").exists() and (first / "report.html").read_bytes() == old_report
    assert _write(first, "10 s").wait(timeout=120) == 0  # finishes the journal, then its own
    assert _complete(first) and not _stages(first) and _users(first) == before
    _runs_whole(first, ("6s", "10s"))


def test_killed_right_after_a_swap_the_users_files_are_in_place_and_folders_follow(
    first: Path,
) -> None:
    """The user's files in a run folder are hard-linked into the new one before the swap, so
    they never leave their place; their folders are moved after it, and a run killed in
    between has them moved by the next."""
    before = _users(first)
    _killed_at(first, "moving", "6 s", "10 s")
    files = ("10s/my-sketch.txt", "10s/pipe")
    assert {name: _entry(first / name) for name in files} == {n: before[n] for n in files}
    assert not (first / "10s" / "drafts").exists()  # in the stage, with the old 10s
    assert _write(first, "6 s").wait(timeout=120) == 0
    assert _users(first) == before and _complete(first) and not _stages(first)


PUBLISH = """
import sys
from pathlib import Path
from hydrotraj.report.publish import publishing
with publishing(Path(sys.argv[1])) as stage:
    for name in sys.argv[2:]:
        (stage / name).parent.mkdir(parents=True, exist_ok=True)
        (stage / name).write_text("new " + name)
"""
"""A publish in its own process (to be killed): the files named, each holding its name."""


def test_a_journal_whose_stage_was_removed_by_hand_leaves_the_old_entries(
    tmp_path: Path,
) -> None:
    """The stage of a killed publish removed by hand: the entries it had not swapped stay
    as they were, and stay hydrotraj's with all their files (so a later run replaces the
    old figure with its folder, not keeping it as if it were the user's)."""
    out = tmp_path / "out"
    _publish(out, {"10s/verdict.json": "old", "10s/figure.png": "old figure"})
    env = {**os.environ, PAUSE_ENV: "journaled"}
    script = [sys.executable, "-c", PUBLISH, str(out), "10s/verdict.json"]
    process = subprocess.Popen(script, stderr=subprocess.PIPE, text=True, env=env)
    assert process.stderr is not None and process.stderr.readline() == "paused at journaled\n"
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    for stage in _stages(out):
        subprocess.run(["rm", "-rf", str(out / stage)], check=True)
    _publish(out, {"6s/verdict.json": "6"})
    assert (out / "10s" / "figure.png").read_text() == "old figure"
    assert {"10s/figure.png", "10s/verdict.json"} <= set(read_manifest(out)["files"])
    _publish(out, {"10s/verdict.json": "again"})
    assert not (out / "10s" / "figure.png").exists() and _complete(out)


def test_killed_after_the_last_swap_the_new_result_is_whole(first: Path) -> None:
    before = _users(first)
    _killed_at(first, "swapped", "6 s", "10 s")
    _runs_whole(first, ("6s", "10s"))
    assert b"T = 6 s" in (first / "report.html").read_bytes()
    assert _users(first) == before and not _complete(first)
    assert _write(first, "6 s").wait(timeout=120) == 0
    assert _complete(first) and not _stages(first)


def test_a_swap_without_the_atomic_exchange_killed_half_way_is_finished(first: Path) -> None:
    """Where the file system cannot exchange, the old entry is moved aside, then the new moved
    in: killed in between, 10s is missing for a moment (its user's files with the old one in
    the stage); the next run puts the new one in and the user's entries back into it."""
    before = _users(first)
    _killed_at(first, "set-aside", "6 s", "10 s", no_exchange=True)
    assert not (first / "10s").exists() and not _complete(first)
    assert _write(first, "6 s").wait(timeout=120) == 0
    assert _complete(first) and not _stages(first)
    assert _users(first) == before
    _runs_whole(first, ("6s", "10s"))


def test_the_fallback_alone_publishes_and_keeps_everything(first: Path) -> None:
    before, folder = _users(first), _entry(first)
    assert _write(first, "6 s", "10 s", no_exchange=True).wait(timeout=120) == 0
    assert _users(first) == before and _entry(first) == folder and _complete(first)
    _runs_whole(first, ("6s", "10s"))


def test_the_atomic_exchange_is_used_where_the_system_has_it(first: Path) -> None:
    """On Linux the old entry is never moved aside: a run told to pause there never does
    (with the fallback it would, and the run folder would be missing for that moment)."""
    process = _write(first, "10 s", pause="set-aside")
    assert process.wait(timeout=60) == 0
    assert process.stderr is not None and "paused" not in process.stderr.read()


def test_two_runs_on_one_folder_both_publish_completely(tmp_path: Path) -> None:
    out = tmp_path / "out"
    runs = [_write(out, "6 s"), _write(out, "10 s")]
    assert [p.wait(timeout=180) for p in runs] == [0, 0]
    _runs_whole(out, ("6s", "10s"))
    assert (out / "report.html").is_file() and _complete(out) and not _stages(out)


def test_an_error_while_staging_changes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("keep")
    with pytest.raises(RuntimeError), publishing(out) as stage:
        (stage / "half.csv").write_text("1,2")
        raise RuntimeError("disk full")
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_a_folder_the_run_made_is_removed_again_on_an_error(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), publishing(tmp_path / "new" / "out") as stage:
        (stage / "half.csv").write_text("1,2")
        raise RuntimeError("disk full")
    assert not (tmp_path / "new").exists()


def test_a_file_in_place_of_the_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "out").write_text("a file")
    with pytest.raises(NotADirectoryError), publishing(tmp_path / "out"):
        pass
    assert (tmp_path / "out").read_text() == "a file"


def _publish(out: Path, files: dict[str, str]) -> None:
    with publishing(out) as stage:
        for name, text in files.items():
            (stage / name).parent.mkdir(parents=True, exist_ok=True)
            (stage / name).write_text(text)


@pytest.mark.parametrize(
    ("plant", "words"),
    [
        ("link", "is a symbolic link where hydrotraj writes its folder 6s"),
        ("file", "a file that is not hydrotraj's"),
        ("folder", "a folder that is not hydrotraj's"),
    ],
)
def test_an_entry_of_the_users_or_a_link_where_the_run_writes_is_refused(
    tmp_path: Path, plant: str, words: str
) -> None:
    """A planted ``OUT/6s`` is never followed nor replaced: refused with nothing changed."""
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    elsewhere.mkdir()
    _publish(out, {"report.html": "old"})
    if plant == "link":
        (out / "6s").symlink_to(elsewhere)
    elif plant == "file":
        (out / "6s").write_text("the user's")
    else:
        (out / "6s").mkdir()
    with pytest.raises(InputError) as caught:
        _publish(out, {"6s/verdict.json": "{}", "report.html": "new"})
    assert words in caught.value.problem and caught.value.field == "--out"
    assert caught.value.source == str(out / "6s")
    assert (out / "report.html").read_text() == "old" and not list(elsewhere.iterdir())
    assert _complete(out) and not _stages(out)


def test_a_user_file_named_like_a_file_of_the_run_is_kept_and_refused(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _publish(out, {"6s/verdict.json": "old"})
    (out / "6s" / "timeseries.csv").write_text("the user's own")
    with pytest.raises(InputError) as caught:
        _publish(out, {"6s/verdict.json": "new", "6s/timeseries.csv": "1,2"})
    assert caught.value.source == str(out / "6s" / "timeseries.csv")
    assert (out / "6s" / "timeseries.csv").read_text() == "the user's own"
    assert (out / "6s" / "verdict.json").read_text() == "old"


def test_what_a_run_does_not_write_again_stays_and_stays_listed(tmp_path: Path) -> None:
    """An earlier run's folder the new run does not write is kept (and still hydrotraj's);
    an old file of a folder written again goes with its folder."""
    out = tmp_path / "out"
    _publish(out, {"6s/verdict.json": "6", "6s/figure.png": "old", "10s/verdict.json": "10"})
    _publish(out, {"6s/verdict.json": "6 again"})
    assert (out / "10s" / "verdict.json").read_text() == "10"
    assert not (out / "6s" / "figure.png").exists()
    assert json.loads((out / MANIFEST).read_text())["files"] == [
        "10s/verdict.json",
        "6s/verdict.json",
    ]
