"""Publishing an output folder all at once: the old complete result or the new, never a mix.

A run is written into a staging folder beside the target (same file system), then everything
of the old target that this run does not replace is carried over into it (hard links, so it
costs nothing), and the two folders are exchanged in one step (Linux ``renameat2`` with
``RENAME_EXCHANGE``). A process killed at any moment leaves the target either as it was or
complete with the new result; what it leaves behind is a hidden staging folder, removed by
the next run once its process is gone.

What hydrotraj wrote is listed in the target's manifest (``.hydrotraj.json``); everything
else in the target (a user's notes, also inside a run folder) is the user's and is kept.
Publishing holds an exclusive lock on the target's parent folder, so two runs on one target
publish one after the other, and the second finds the first's result to carry over.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import json
import os
import secrets
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path

MANIFEST = ".hydrotraj.json"
"""In a published folder: the entries and files hydrotraj wrote there."""
PAUSE_ENV = "HYDROTRAJ_TEST_PAUSE"
"""Test hook: the name of a step (``staged``, ``carried``, ``swapped``) to pause at for the
kill tests; unset in normal use."""

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _staging_prefix(target: Path) -> str:
    return f".{target.name}.hydrotraj-"


def _pause(step: str) -> None:
    if os.environ.get(PAUSE_ENV) == step:
        sys.stderr.write(f"paused at {step}\n")
        sys.stderr.flush()
        time.sleep(120)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically; False where the system cannot (then the caller falls back)."""
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    result = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(a), None, str(b))


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _recover_and_clean(target: Path) -> None:
    """Undo a fallback swap killed half way; remove the staging folders of dead runs."""
    prefix = _staging_prefix(target)
    leftovers = sorted(
        (p for p in target.parent.iterdir() if p.name.startswith(prefix)),
        key=lambda p: p.stat().st_mtime,
    )
    if not target.exists():
        olds = [p for p in leftovers if p.name.startswith(prefix + "old-")]
        if olds:
            olds[-1].rename(target)
            leftovers.remove(olds[-1])
    for path in leftovers:
        pid = path.name.removeprefix(prefix).removeprefix("old-").split("-")[0]
        if pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(path, ignore_errors=True)


def _read_manifest(folder: Path) -> set[str]:
    try:
        data = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        return {str(p) for p in data["files"]}
    except (OSError, ValueError, KeyError, TypeError):
        return set()


def _files_below(folder: Path) -> list[str]:
    return sorted(
        str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() or p.is_symlink()
    )


def _carry_over(old: Path, new: Path, ours: set[str]) -> list[str]:
    """Hard-link into ``new`` every file of ``old`` that ``new`` does not replace.

    A file hydrotraj wrote (in ``ours``) under an entry that the new run writes again is
    replaced; everything else stays: the user's files, and earlier runs' folders the new run
    does not write. Returns the carried files that were hydrotraj's.
    """
    replaced_entries = {p.name for p in new.iterdir()}
    kept_ours = []
    for relative in _files_below(old):
        entry = relative.split(os.sep)[0]
        if entry == MANIFEST:
            continue
        if relative in ours and entry in replaced_entries:
            continue
        source, destination = old / relative, new / relative
        if destination.exists() or destination.is_symlink():
            continue  # a user file named like one of this run's: the run's wins
        destination.parent.mkdir(parents=True, exist_ok=True)
        if source.is_symlink():
            os.symlink(os.readlink(source), destination)
        else:
            try:
                os.link(source, destination)
            except OSError:
                shutil.copy2(source, destination)
        if relative in ours:
            kept_ours.append(relative)
    return kept_ours


@contextlib.contextmanager
def publishing(target: Path) -> Iterator[Path]:
    """Yield an empty staging folder; on success publish it as ``target`` (see module doc).

    On an exception nothing in ``target`` changes and the staging folder is removed.
    """
    target = Path(os.path.abspath(target))
    target.parent.mkdir(parents=True, exist_ok=True)
    if target.exists() and not target.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "exists and is not a folder", str(target))
    with _locked(target.parent):
        _recover_and_clean(target)
    stage = target.parent / f"{_staging_prefix(target)}{os.getpid()}-{secrets.token_hex(4)}"
    stage.mkdir()
    try:
        yield stage
        _pause("staged")
        written = _files_below(stage)
        with _locked(target.parent):
            _recover_and_clean(target)
            kept = _carry_over(target, stage, _read_manifest(target)) if target.exists() else []
            (stage / MANIFEST).write_text(
                json.dumps({"files": sorted(written + kept)}, indent=1) + "\n", encoding="utf-8"
            )
            _pause("carried")
            if not target.exists():
                stage.rename(target)
            elif not _exchange(stage, target):
                old = stage.with_name(
                    f"{_staging_prefix(target)}old-{os.getpid()}-{stage.name[-8:]}"
                )
                target.rename(old)
                stage.rename(target)
                stage = old
            _pause("swapped")
    finally:
        shutil.rmtree(stage, ignore_errors=True)
