"""One writer per output folder: a second run is refused at once, naming who holds the
folder; a holder killed with SIGKILL frees it; the lock leaves nothing behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from hydrotraj.errors import InputError
from hydrotraj.files.lock import LOCK_NAME, output_lock

HOLD = """
import sys, time
from pathlib import Path
from hydrotraj.files.lock import output_lock
with output_lock(Path(sys.argv[1]), "hydrotraj sweep"):
    print("locked", flush=True)
    time.sleep(120)
"""


def test_a_second_process_is_refused_naming_the_holder_until_it_is_killed(
    tmp_path: Path,
) -> None:
    out = tmp_path / "out"
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(InputError) as refused, output_lock(out, "hydrotraj check"):
            pytest.fail("the folder was locked twice")
        message = str(refused.value)
        assert message.startswith(f"{out}: --out: is being written by another hydrotraj run")
        assert f"(hydrotraj sweep, pid {holder.pid}, since 20" in message
        assert message.endswith("wait for it or choose another folder")
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # The kernel released the dead holder's lock: the folder is free, its stale lock file
    # taken over.
    with output_lock(out, "hydrotraj sweep"):
        (out / "result.txt").write_text("mine")
    assert sorted(os.listdir(out)) == ["result.txt"]


def test_the_lock_is_reentrant_in_a_thread_and_exclusive_between_threads(
    tmp_path: Path,
) -> None:
    out = tmp_path / "out"
    refusals: list[str] = []

    def other_thread() -> None:
        try:
            with output_lock(out, "other"):
                pass
        except InputError as err:
            refusals.append(str(err))

    with output_lock(out, "hydrotraj sweep"), output_lock(out, "run_sweep"):
        thread = threading.Thread(target=other_thread)
        thread.start()
        thread.join()
        assert (out / LOCK_NAME).exists()
    assert len(refusals) == 1 and f"pid {os.getpid()}" in refusals[0]
    # Released on the way out of the outer block only, and removed; the folder it made for
    # a run that wrote nothing is gone too.
    assert not out.exists()


def test_a_folder_that_was_there_is_kept_and_a_planted_link_is_not_followed(
    tmp_path: Path,
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    with output_lock(out, "hydrotraj sweep"):
        pass
    assert out.is_dir() and not list(out.iterdir())
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (out / LOCK_NAME).symlink_to(victim)
    with pytest.raises(InputError, match="symbolic link"), output_lock(out, "x"):
        pass
    assert victim.read_text() == "precious"
    (out / LOCK_NAME).unlink()
    (tmp_path / "file").write_text("")
    with (
        pytest.raises(InputError, match="expected a folder, found a file"),
        output_lock(tmp_path / "file", "x"),
    ):
        pass


def test_a_holder_that_has_not_written_its_name_yet_is_still_refused(tmp_path: Path) -> None:
    """Between another run's lock and its note of who it is, the message says so (the lock
    file may hold anything: it is never echoed beyond its checked fields)."""
    import fcntl

    out = tmp_path / "out"
    out.mkdir()
    fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT)
    os.write(fd, b"\x1b[31mnot json")
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        start = time.monotonic()
        with pytest.raises(InputError) as refused, output_lock(out, "x"):
            pass
        assert time.monotonic() - start < 30  # refused at once, never waiting (a hang guard)
        assert "not written in its lock" in str(refused.value)
        assert "\x1b" not in str(refused.value)
    finally:
        os.close(fd)
