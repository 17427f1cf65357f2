"""One writer per output folder: an advisory lock held for a whole run.

``FOLDER/.hydrotraj.lock`` is locked with ``flock`` (exclusive, never waiting): the kernel
releases it when the holder's process ends, however it ends (``kill -9`` included), so a
dead run never keeps a folder locked. Once locked, the holder writes who it is (pid, command,
start time) into the file, so a second run can say who holds the folder. The file is removed
when the run ends (while still locked); one left by a killed run means nothing and is taken
over by the next.

The lock is re-entrant within a thread: a command that holds it may call code that takes it
again (``hydrotraj sweep`` around ``run_sweep``). Another thread or process is refused at
once with an :class:`~hydrotraj.errors.InputError` naming the holder.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hydrotraj.errors import InputError

LOCK_NAME = ".hydrotraj.lock"
"""The lock file inside an output folder (not a result, not a user's file)."""
_HOLDER_BYTES = 512
"""At most this much of a lock file is read to name its holder (it may be anything)."""

_held = threading.local()
"""This thread's locked folders: resolved path -> depth of nesting."""


@contextmanager
def output_lock(folder: Path, command: str) -> Iterator[None]:
    """Hold ``folder``'s lock for the body: the folder is created if missing (and removed
    again at the end if it is still empty).

    Args:
        folder: the output folder (``--out``).
        command: who is writing, for the message another run gets (``"hydrotraj sweep"``).

    Raises:
        InputError: another run holds the folder (naming its pid, command and start time),
            or the folder cannot be made or locked (a file in its place, a symbolic link as
            the lock file, no permission).
    """
    folder = Path(folder)
    created = _make_folder(folder)
    key = str(folder.resolve())
    depth = getattr(_held, "folders", {})
    if key in depth:  # this thread already holds it
        depth[key] += 1
        try:
            yield
        finally:
            depth[key] -= 1
        return
    fd = _acquire(folder, command)
    _held.folders = depth
    depth[key] = 1
    try:
        yield
    finally:
        del depth[key]
        _release(folder, fd)
        _remove_if_empty(created)


def _make_folder(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; the ones created, deepest first."""
    created = []
    at = folder
    while not os.path.lexists(at):
        created.append(at)
        if at.parent == at:
            break
        at = at.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise InputError(str(folder), "--out", "expected a folder, found a file") from None
    except OSError as err:
        raise InputError(
            str(folder), "--out", f"cannot make the folder ({err.strerror or err})"
        ) from None
    if not folder.is_dir():
        raise InputError(str(folder), "--out", "expected a folder, found a file")
    return created


def _acquire(folder: Path, command: str) -> int:
    """The lock file's descriptor, locked and naming this process as its holder."""
    path = folder / LOCK_NAME
    while True:
        fd = _open(path, folder)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise InputError(
                str(folder),
                "--out",
                f"is being written by another hydrotraj run ({holder}); wait for it or "
                "choose another folder",
            ) from None
        except OSError as err:
            os.close(fd)
            raise InputError(
                str(folder), "--out", f"cannot lock it ({err.strerror or err})"
            ) from None
        # The file may have been removed by its last holder between our open and our lock:
        # a lock on a removed file excludes nobody, so open the current one again.
        if _same_file(fd, path):
            break
        os.close(fd)
    since = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime())
    holder = json.dumps({"pid": os.getpid(), "command": command, "since": since})
    with contextlib.suppress(OSError):  # who holds it is for messages only
        os.ftruncate(fd, 0)
        os.pwrite(fd, holder.encode() + b"\n", 0)
    return fd


def _open(path: Path, folder: Path) -> int:
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC
    try:
        return os.open(path, flags, 0o666)
    except OSError as err:
        if err.errno == errno.ELOOP:
            problem = f"{LOCK_NAME} in it is a symbolic link; remove the link"
        else:
            problem = f"cannot lock it ({err.strerror or err})"
        raise InputError(str(folder), "--out", problem) from None


def _same_file(fd: int, path: Path) -> bool:
    try:
        now = os.stat(path, follow_symlinks=False)
    except OSError:
        return False
    mine = os.fstat(fd)
    return (mine.st_dev, mine.st_ino) == (now.st_dev, now.st_ino)


def _holder(fd: int) -> str:
    """``hydrotraj sweep, pid 4242, since 2026-12-17 22:40:03`` from a lock file, or what is
    known of it (the holder may not have written it yet, or it may be another program's)."""
    try:
        data = json.loads(os.pread(fd, _HOLDER_BYTES, 0).decode("utf-8"))
        pid, command, since = data["pid"], data["command"], data["since"]
    except (OSError, ValueError, TypeError, KeyError):
        return "which one is not written in its lock yet"
    if not (isinstance(pid, int) and isinstance(command, str) and isinstance(since, str)):
        return "which one is not written in its lock"
    return f"{command[:80]}, pid {pid}, since {since[:40]}"


def _release(folder: Path, fd: int) -> None:
    # Removed while still locked: a run that opened it meanwhile sees it gone and retries.
    with contextlib.suppress(OSError):
        if _same_file(fd, folder / LOCK_NAME):
            os.unlink(folder / LOCK_NAME)
    os.close(fd)


def _remove_if_empty(created: list[Path]) -> None:
    """A run that wrote nothing leaves no folder behind it made."""
    for folder in created:
        try:
            folder.rmdir()
        except OSError:
            return
