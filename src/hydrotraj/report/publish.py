"""Publishing into an output folder: hydrotraj's own entries replaced, everything else kept.

The folder itself stays: the same inode, mode, owner and setgid bit (``--out .`` leaves the
shell where it was). What hydrotraj wrote there is listed in the folder's manifest
(:data:`MANIFEST`, ``"files"``: paths relative to the folder); their top-level entries (a
run folder ``6s``, ``report.html``) are hydrotraj's entries. Every other entry (files,
folders, empty or not, FIFOs, sockets, symbolic links) is the user's and is never changed,
also inside one of hydrotraj's run folders (a user's notes in ``6s/``).

A publish is a journal of atomic steps, under an exclusive lock on the folder (``flock``)
so that runs publish one after another:

1. *stage*: the run writes its entries into a hidden stage inside the folder (same file
   system), ``.hydrotraj-stage-<pid>-<hex>/run/``;
2. *check*: an entry to write that is a symbolic link, or the user's (not in the manifest),
   or of the other kind (a file where a folder goes) is refused (:func:`check_target`);
   the user's files in a hydrotraj folder about to be replaced are hard-linked into the
   staged one (so they never leave their place);
3. *journal*: the manifest is replaced (atomically) by one whose ``"state"`` is
   ``"publishing"``, naming the stage and the inode of every staged entry;
4. *swap*: each entry in turn is exchanged with the old one (``renameat2`` with
   ``RENAME_EXCHANGE``: one atomic step; where the file system cannot, the old is moved
   aside and the new moved in), then what is left of the user's in the old entry (their
   folders) is moved into the new one;
5. *complete*: the manifest, ``"state": "complete"``, lists the new files; the stage (with
   the old entries) is removed.

One folder holds one command's results for one set of inputs: the manifest names its
:class:`Producer` (the command, its input files' hashes, the changes made to them), and a
run of another command, or of other inputs, is refused (:func:`check_target`), saying
which; with ``force`` it replaces them: hydrotraj's files of the old results that the new
run does not write are removed once its entries are in (the user's entries stay). A
sweep's folder (``study.json``, no manifest) is refused to every other command.

Killed before 3 the folder is exactly as it was (the dead run's stage is removed by the
next). From 3 on, each of hydrotraj's entries is either old or new, whole, never half
written; the set is complete when the manifest says ``"complete"``, and the next publish
into the folder first finishes the journal (rolls forward: the staged entries were complete
before it was written). The kill tests pause at each step (:data:`PAUSE_ENV`).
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
import stat
import sys
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from hydrotraj.errors import InputError

MANIFEST = ".hydrotraj.json"
"""In a published folder: the files hydrotraj wrote there, and the state of its publish."""
STAGE_PREFIX = ".hydrotraj-stage-"
"""The hidden stage of a run inside the output folder: ``<prefix><pid>-<hex>``."""
PAUSE_ENV = "HYDROTRAJ_TEST_PAUSE"
"""Test hook: the name of a step to pause at for the kill tests (``staged``, ``journaled``;
for the first entry ``set-aside`` inside a swap without the atomic exchange, ``moving``
after its swap, ``exchanged`` once the user's entries are in it; ``swapped``); unset in
normal use."""
NO_EXCHANGE_ENV = "HYDROTRAJ_TEST_NO_EXCHANGE"
"""Test hook: set, swaps take the fallback a file system without ``RENAME_EXCHANGE`` gets
(the old entry moved aside, then the new moved in); unset in normal use."""
MAX_MANIFEST_BYTES = 16_000_000
"""A manifest larger than this is not hydrotraj's (it lists a few hundred files)."""

_RENAME_NOREPLACE = 1
_RENAME_EXCHANGE = 2
_RUN = "run"
"""The stage's folder of the new entries (yielded to the writer)."""
_ASIDE = "aside"
"""The stage's folder of old entries moved aside by a swap without the atomic exchange."""


class _UnsupportedError(OSError):
    """The system cannot do the atomic rename asked for (no ``renameat2``, or its flag)."""


def _pause(step: str) -> None:
    if os.environ.get(PAUSE_ENV) == step:
        sys.stderr.write(f"paused at {step}\n")
        sys.stderr.flush()
        time.sleep(120)


# --- atomic renames between two folders ------------------------------------------------------


@cache
def _renameat2():
    """libc's ``renameat2`` (Linux, glibc 2.28+), or None."""
    if not sys.platform.startswith("linux"):
        return None
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    return getattr(libc, "renameat2", None)


def _rename_flagged(src_fd: int, src: str, dst_fd: int, dst: str, flags: int) -> None:
    """``renameat2(src_fd, src, dst_fd, dst, flags)``; names are single path components, so
    no link is ever followed.

    Raises:
        _UnsupportedError: the system or the file system cannot.
        OSError: as rename(2) (``EEXIST`` with ``RENAME_NOREPLACE``, ``ENOENT``...).
    """
    call = _renameat2()
    if call is None:
        raise _UnsupportedError(errno.ENOSYS, "renameat2 is not available")
    if call(src_fd, os.fsencode(src), dst_fd, os.fsencode(dst), flags) == 0:
        return
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        raise _UnsupportedError(code, os.strerror(code))
    raise OSError(code, os.strerror(code), dst)


def _exchange(src_fd: int, src: str, dst_fd: int, dst: str) -> bool:
    """Swap two entries in one atomic step; False where the file system cannot."""
    if os.environ.get(NO_EXCHANGE_ENV):
        return False
    try:
        _rename_flagged(src_fd, src, dst_fd, dst, _RENAME_EXCHANGE)
    except _UnsupportedError:
        return False
    return True


def _move_new(src_fd: int, src: str, dst_fd: int, dst: str) -> None:
    """Move an entry where nothing is; never over something that appeared meanwhile."""
    try:
        _rename_flagged(src_fd, src, dst_fd, dst, _RENAME_NOREPLACE)
    except _UnsupportedError:
        # Under the folder's lock nobody else publishes; a user's entry made in between
        # these two calls is the race left where the system has no RENAME_NOREPLACE.
        if _lstat(dst_fd, dst) is not None:
            raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), dst) from None
        os.rename(src, dst, src_dir_fd=src_fd, dst_dir_fd=dst_fd)


# --- small helpers on folder descriptors -----------------------------------------------------


def _lstat(dir_fd: int, name: str) -> os.stat_result | None:
    try:
        return os.stat(name, dir_fd=dir_fd, follow_symlinks=False)
    except FileNotFoundError:
        return None


def _open_folder(name: str | Path, dir_fd: int | None = None, follow: bool = False) -> int:
    flags = os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC | (0 if follow else os.O_NOFOLLOW)
    return os.open(name, flags, dir_fd=dir_fd)


@contextlib.contextmanager
def _folder(name: str, dir_fd: int) -> Iterator[int | None]:
    """A descriptor of the folder ``name`` in ``dir_fd`` (None if it is not a folder)."""
    try:
        fd = _open_folder(name, dir_fd)
    except OSError:  # missing, not a folder, or a link (never followed)
        yield None
        return
    try:
        yield fd
    finally:
        os.close(fd)


@contextlib.contextmanager
def _locked(fd: int) -> Iterator[None]:
    """The folder's publish lock (exclusive, waiting): runs publish one after another."""
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_tree(dir_fd: int, name: str) -> None:
    """Remove the folder ``name`` (links in it are removed, never followed)."""
    with contextlib.suppress(OSError):
        shutil.rmtree(name, dir_fd=dir_fd)


# --- the manifest ----------------------------------------------------------------------------


def read_manifest(folder: Path) -> dict:
    """The manifest of an output folder: ``{"files": [...], "state": "complete" |
    "publishing", ...}``; an empty one where there is none or it cannot be read (a folder
    hydrotraj never published into). A link in its place is not followed."""
    try:
        fd = _open_folder(folder, follow=True)
    except OSError:
        return {"files": [], "state": "complete"}
    try:
        return _manifest(fd)
    finally:
        os.close(fd)


def _manifest(target_fd: int) -> dict:
    try:
        fd = os.open(MANIFEST, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC, dir_fd=target_fd)
        try:
            raw = os.read(fd, MAX_MANIFEST_BYTES + 1)
        finally:
            os.close(fd)
        if len(raw) > MAX_MANIFEST_BYTES:
            raise ValueError("not hydrotraj's manifest")
        data = json.loads(raw.decode("utf-8"))
        if not isinstance(data["files"], list) or not all(
            isinstance(f, str) for f in data["files"]
        ):
            raise ValueError("not hydrotraj's manifest")
        data.setdefault("state", "complete")  # written before the journal had states
        return data
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return {"files": [], "state": "complete"}


def _write_manifest(target_fd: int, document: dict) -> None:
    """Replace the manifest in one step: a fresh hidden file (named like a stage, so a run
    killed before the rename leaves nothing the next run does not remove), renamed over it."""
    temporary = f"{STAGE_PREFIX}{os.getpid()}-{secrets.token_hex(4)}.json"
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    fd = os.open(temporary, flags, 0o666, dir_fd=target_fd)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(json.dumps(document, indent=1) + "\n")
        os.rename(temporary, MANIFEST, src_dir_fd=target_fd, dst_dir_fd=target_fd)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary, dir_fd=target_fd)
        raise


def _existing(target_fd: int, files: Iterable[str]) -> list[str]:
    """Of ``files`` (relative paths), those there, sorted."""
    there = []
    for relative in sorted(set(files)):
        with contextlib.suppress(OSError):
            os.stat(relative, dir_fd=target_fd, follow_symlinks=False)
            there.append(relative)
    return there


def _ours(files: Iterable[str], relative: str) -> bool:
    """Whether hydrotraj wrote ``relative`` (a file it listed, or a folder holding one)."""
    return any(f == relative or f.startswith(relative + "/") for f in files)


# --- who wrote a folder ----------------------------------------------------------------------

STUDY_MARKER = "study.json"
"""What marks a sweep's folder (written by the sweep, beside its ``cases/``)."""


@dataclass(frozen=True)
class Producer:
    """What wrote an output folder: the command and what it was run on.

    Attributes:
        command: ``check`` (``demo`` too: the check of the built-in example), ``optimize``,
            ``loadchart``.
        inputs: (role, path, sha256) of every input file (None: not read yet, so only the
            command is compared); changes: the changes made to them
            (``"machine: actuators.lift_cylinder.bore = '125 mm'"``).
    """

    command: str
    inputs: tuple[tuple[str, str, str], ...] | None = ()
    changes: tuple[str, ...] = ()

    @classmethod
    def of(cls, command: str, inputs: Iterable, changes: Iterable[tuple[str, str]] = ()):
        """From the files read (:class:`~hydrotraj.files.provenance.InputFile`) and a
        case's changes (file, change)."""
        files = tuple((f.role, f.path, f.sha256) for f in inputs)
        return cls(command, files, tuple(f"{file}: {change}" for file, change in changes))

    def to_dict(self) -> dict:
        return {
            "command": self.command,
            "inputs": [{"role": r, "path": p, "sha256": h} for r, p, h in self.inputs or ()],
            "changes": list(self.changes),
        }

    def differs(self, known: dict) -> str:
        """Why results written by ``known`` (a manifest's ``"producer"``) are not this
        one's (another command, other inputs), or ""."""
        if known.get("command") != self.command:
            return f"the results of hydrotraj {known.get('command', 'an unknown command')}"
        if self.inputs is None:
            return ""
        try:
            theirs = [(f["role"], f["sha256"]) for f in known.get("inputs", [])]
            changes = [str(c) for c in known.get("changes", [])]
        except (TypeError, KeyError):
            return f"the results of hydrotraj {self.command} of other inputs"
        if theirs != [(role, digest) for role, _, digest in self.inputs]:
            paths = ", ".join(str(f.get("path", "?")) for f in known.get("inputs", []))
            return f"the results of hydrotraj {self.command} of other inputs ({paths or 'none'})"
        if changes != list(self.changes):
            return f"the results of hydrotraj {self.command} with other changes to its inputs"
        return ""


def held_results(target: Path) -> str:
    """What another command published into ``target`` (``"the results of hydrotraj check
    (10s, 6s, report.html)"``), or "" where it holds none: a sweep writes only into a folder
    of its own, as no other command writes into a sweep's."""
    manifest = read_manifest(Path(os.path.abspath(target)))
    if not manifest["files"]:
        return ""
    known = manifest.get("producer")
    command = known.get("command") if isinstance(known, dict) else None
    entries = sorted({str(f).split("/", 1)[0] for f in manifest["files"]})
    shown = ", ".join(entries[:6]) + (", ..." if len(entries) > 6 else "")
    return f"the results of hydrotraj {command or 'another command'} ({shown})"


def _producer_problem(target: Path, manifest: dict, producer: Producer | None) -> str:
    """Why ``producer`` may not write into ``target`` as it is: a sweep's folder; another
    command's or other inputs' results (said as "holds ..."); "" where it may."""
    if producer is None:
        return ""
    known = manifest.get("producer")
    if not manifest["files"] and (target / STUDY_MARKER).exists():
        return "a sweep's results (study.json, cases/)"
    if not isinstance(known, dict) or not manifest["files"]:
        return ""  # a folder from before producers were written, or empty
    return producer.differs(known)


# --- checking where a run will write ---------------------------------------------------------


def _refused(path: Path, problem: str) -> InputError:
    return InputError(str(path), "--out", problem)


def _check_folder_itself(target: Path) -> None:
    """The output folder is a folder (or can be made one), and can be written."""
    if os.path.lexists(target) and not target.is_dir():
        what = "a symbolic link to nothing" if not target.exists() else "a file"
        raise _refused(target, f"expected a folder, found {what}")
    existing = target
    while not os.path.lexists(existing):
        existing = existing.parent
    if not existing.is_dir():
        raise _refused(
            target, f"cannot be made: {existing} is a file, not a folder; choose another folder"
        )
    if not os.access(existing, os.W_OK | os.X_OK):
        raise _refused(target, f"cannot write there ({existing}: permission denied)")


def check_target(
    target: Path,
    files: Iterable[str] = (),
    producer: Producer | None = None,
    force: bool = False,
) -> None:
    """Refuse at once an output folder this run could not publish into, before any work.

    ``files``: paths relative to ``target`` the run will write (``6s/verdict.json``,
    ``report.html``); an entry with a ``/`` in its path is a folder. Refused: ``target``
    not a folder (or under a file), or not writable; an entry to write that is a symbolic
    link (never followed), that is not hydrotraj's (not in the manifest: the user's, kept),
    or of the other kind (a file where hydrotraj writes a folder); a file to write inside
    one of hydrotraj's folders that is a link or the user's. With a ``producer``: a folder
    holding a sweep's results, or another command's or other inputs' (without ``force``).

    Raises:
        InputError: naming the path (field ``--out``) and what to do.
    """
    target = Path(os.path.abspath(target))
    _check_folder_itself(target)
    if not target.is_dir():
        return
    manifest = read_manifest(target)
    _check_producer(target, manifest, producer, force)
    ours = manifest["files"]
    for path in sorted({*files}):
        _check_path(target, path, ours)


def _check_producer(target: Path, manifest: dict, producer: Producer | None, force: bool) -> None:
    problem = _producer_problem(target, manifest, producer)
    if not problem:
        return
    if problem.startswith("a sweep's"):
        raise _refused(
            target,
            f"holds {problem}, which no other command replaces: choose another folder",
        )
    if not force:
        raise _refused(
            target,
            f"holds {problem}; choose another folder, or --force to replace them",
        )


def _check_path(target: Path, relative: str, ours: list[str]) -> None:
    entry, _, inside = relative.partition("/")
    _check_one(target, entry, "folder" if inside else "file", ours)
    if inside:
        _check_one(target, relative, "file", ours)


def _check_one(target: Path, relative: str, kind: str, ours: list[str]) -> None:
    path = target / relative
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return
    except NotADirectoryError:  # under a file: refused at the file's own entry
        return
    if stat.S_ISLNK(info.st_mode):
        raise _refused(
            path,
            f"is a symbolic link where hydrotraj writes its {kind} {relative}; it never writes "
            "through a link: remove the link or choose another folder",
        )
    is_folder = stat.S_ISDIR(info.st_mode)
    if not _ours(ours, relative):
        found = "a folder" if is_folder else "a file"
        raise _refused(
            path,
            f"{found} that is not hydrotraj's (the folder's {MANIFEST} does not list it) is "
            f"where this run writes its {kind} {relative}; move it away or choose another folder",
        )
    if is_folder != (kind == "folder"):
        found = "a folder" if is_folder else "a file"
        raise _refused(path, f"is {found} where hydrotraj writes its {kind} {relative}")
    if is_folder and not os.access(path, os.W_OK | os.X_OK):
        raise _refused(path, "cannot be replaced (permission denied)")


# --- publishing ------------------------------------------------------------------------------


def _make_target(target: Path) -> list[Path]:
    """Make the output folder and its missing parents; the ones made, deepest first."""
    made = []
    at = target
    while not os.path.lexists(at):
        made.append(at)
        at = at.parent
    if os.path.lexists(target) and not target.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "exists and is not a folder", str(target))
    target.mkdir(parents=True, exist_ok=True)
    return made


def _remove_if_empty(made: list[Path]) -> None:
    """A run that published nothing leaves no folder it made."""
    for folder in made:
        try:
            folder.rmdir()
        except OSError:
            return


def _remove_dead_stages(target_fd: int, keep: str = "") -> None:
    """Remove the stages of runs that are gone (killed before their journal)."""
    for name in os.listdir(target_fd):
        if not name.startswith(STAGE_PREFIX) or name == keep:
            continue
        pid = name.removeprefix(STAGE_PREFIX).split("-")[0]
        if pid.isdigit() and not _alive(int(pid)):
            _remove_tree(target_fd, name)
            with contextlib.suppress(OSError):  # a manifest's temporary file
                os.unlink(name, dir_fd=target_fd)


@contextlib.contextmanager
def publishing(
    target: Path, producer: Producer | None = None, force: bool = False
) -> Iterator[Path]:
    """Yield an empty staging folder; on success publish what it holds into ``target``
    (see the module doc): hydrotraj's entries of the same names replaced, everything else
    in ``target`` kept, ``target`` itself unchanged. The manifest names the ``producer``;
    results of another producer there are refused, or with ``force`` replaced (their files
    the new run does not write removed).

    On an exception before the swap nothing in ``target`` changes and the stage is removed
    (and ``target`` too if this call made it and it is empty).

    Raises:
        NotADirectoryError: ``target`` is a file.
        InputError: where the run writes, a link, the user's entry or one of the other kind
            (:func:`check_target`).
        OSError: the folder cannot be written.
    """
    target = Path(os.path.abspath(target))
    made = _make_target(target)
    target_fd = _open_folder(target, follow=True)
    stage = f"{STAGE_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
    keep_stage = published = False
    try:
        os.mkdir(stage, dir_fd=target_fd)
        os.mkdir(f"{stage}/{_RUN}", dir_fd=target_fd)
        yield target / stage / _RUN
        _pause("staged")
        with _locked(target_fd):
            # Under the lock no other run publishes: a journal left is a dead run's.
            _finish_interrupted(target_fd)
            _remove_dead_stages(target_fd, keep=stage)
            journal = _prepare(target, target_fd, stage, producer, force)
            keep_stage = True  # from here on the journal names the stage
            _pause("journaled")
            _finish(target_fd, journal)
            keep_stage, published = False, True
    finally:
        if not keep_stage:
            _remove_tree(target_fd, stage)
        os.close(target_fd)
        if not published:
            _remove_if_empty(made)


def _prepare(
    target: Path, target_fd: int, stage: str, producer: Producer | None, force: bool
) -> dict:
    """Check the staged entries against the folder, carry the user's files into them, and
    write the journal; returns the manifest written."""
    manifest = _manifest(target_fd)
    _check_producer(target, manifest, producer, force)
    replacing = bool(_producer_problem(target, manifest, producer))  # with force
    before = manifest["files"]
    run = target / stage / _RUN
    written = sorted(str(p.relative_to(run)) for p in run.rglob("*") if not p.is_dir())
    names = sorted(os.listdir(run))
    for name in names:
        kind = "folder" if (run / name).is_dir() and not (run / name).is_symlink() else "file"
        _check_one(target, name, kind, before)
    for path in written:
        if "/" in path:
            _check_one(target, path, "file", before)
    with _folder(f"{stage}/{_RUN}", target_fd) as run_fd:
        assert run_fd is not None
        for name in names:
            _link_users_files(target_fd, run_fd, name, before)
        inodes = {name: _lstat(run_fd, name).st_ino for name in names}  # type: ignore[union-attr]
    kept = [f for f in before if f.split("/")[0] not in names]
    journal = {
        "files": sorted({*written, *([] if replacing else kept)}),
        "state": "publishing",
        "journal": {
            "stage": stage,
            "entries": inodes,
            "before": before,
            "remove": kept if replacing else [],
        },
    }
    if producer is not None:
        journal["producer"] = producer.to_dict()
    _write_manifest(target_fd, journal)
    return journal


def _link_users_files(target_fd: int, run_fd: int, name: str, ours: list[str]) -> None:
    """Hard-link into the staged folder ``name`` the user's entries (not folders) in the
    folder it replaces: the same inodes, so they never leave their place. What cannot be
    linked (a folder, another user's file under protected hard links) is moved after the
    swap (:func:`_move_users_entries`)."""
    with _folder(name, target_fd) as old_fd, _folder(name, run_fd) as new_fd:
        if old_fd is None or new_fd is None:
            return
        for child in os.listdir(old_fd):
            info = _lstat(old_fd, child)
            if info is None or stat.S_ISDIR(info.st_mode) or _ours(ours, f"{name}/{child}"):
                continue
            with contextlib.suppress(OSError):
                os.link(child, child, src_dir_fd=old_fd, dst_dir_fd=new_fd, follow_symlinks=False)


def _finish_interrupted(target_fd: int) -> None:
    """Finish a publish whose journal is in the manifest (its run was killed or failed)."""
    manifest = _manifest(target_fd)
    if manifest.get("state") == "publishing" and isinstance(manifest.get("journal"), dict):
        _finish(target_fd, manifest)


def _finish(target_fd: int, manifest: dict) -> None:
    """Swap every journaled entry in (those not in yet), move the user's entries left in
    the old ones, mark the manifest complete and remove the stage. Each step can be taken
    again after a kill at any point: it looks first whether it is done. A stage that is
    gone (removed by hand) leaves the entries not yet swapped as they were."""
    journal = manifest["journal"]
    stage, before = str(journal["stage"]), [str(f) for f in journal.get("before", [])]
    entries = {str(k): int(v) for k, v in dict(journal["entries"]).items()}
    if stage.startswith(STAGE_PREFIX) and "/" not in stage:
        with _folder(stage, target_fd) as stage_fd:
            if stage_fd is not None:
                _swap_all(target_fd, stage_fd, entries, before)
    _remove_replaced(target_fd, [str(f) for f in journal.get("remove", [])])
    # Listed: what is there of the new files and of the old ones (of entries not replaced).
    files = _existing(target_fd, [*manifest["files"], *before])
    complete: dict = {"files": files, "state": "complete"}
    if isinstance(manifest.get("producer"), dict):
        complete["producer"] = manifest["producer"]
    _write_manifest(target_fd, complete)
    _remove_tree(target_fd, stage)


def _remove_replaced(target_fd: int, files: list[str]) -> None:
    """Remove the old results' files (relative paths the manifest listed) that a replacing
    run does not write, then their folders where nothing is left in them: hydrotraj's
    files only, so the user's stay, and their folders with them. Links are not followed
    (each file is unlinked in its folder); a file already gone is fine (a run killed here
    is finished by the next)."""
    folders: set[str] = set()
    for relative in files:
        parts = relative.split("/")
        if not relative or relative.startswith("/") or ".." in parts or "" in parts:
            continue  # never outside the folder, whatever a manifest says
        with contextlib.ExitStack() as stack:
            fd: int | None = target_fd
            for part in parts[:-1]:  # one component at a time: no link is followed
                fd = stack.enter_context(_folder(part, fd)) if fd is not None else None
            if fd is None:
                continue
            info = _lstat(fd, parts[-1])
            if info is not None and not stat.S_ISDIR(info.st_mode):
                with contextlib.suppress(OSError):
                    os.unlink(parts[-1], dir_fd=fd)
        folders.update("/".join(parts[:k]) for k in range(1, len(parts)))
    for folder in sorted(folders):
        if "/" in folder:
            continue  # hydrotraj writes one level of folders: a deeper one is not its
        with contextlib.suppress(OSError):  # not empty: the user's entries are in it
            os.rmdir(folder, dir_fd=target_fd)


def _swap_all(target_fd: int, stage_fd: int, entries: dict[str, int], before: list[str]) -> None:
    with _folder(_RUN, stage_fd) as run_fd:
        for i, (name, inode) in enumerate(entries.items()):
            if run_fd is not None:
                _swap_in(target_fd, stage_fd, run_fd, name, inode)
            if i == 0:
                _pause("moving")
            _move_users_entries(target_fd, stage_fd, run_fd, name, inode, before)
            if i == 0:
                _pause("exchanged")
    _pause("swapped")


def _swap_in(target_fd: int, stage_fd: int, run_fd: int, name: str, inode: int) -> None:
    """Put the staged entry ``name`` (of ``inode``) in the folder, the old one (if any)
    into the stage: one exchange, or the old moved aside and the new moved in."""
    here = _lstat(target_fd, name)
    if here is not None and here.st_ino == inode:
        return  # done before a kill
    staged = _lstat(run_fd, name)
    if staged is None or staged.st_ino != inode:
        return  # removed from the stage by hand: the entry stays as it was
    if here is None:  # a new entry, or a swap without the exchange killed half way
        _move_new(run_fd, name, target_fd, name)
        return
    if _exchange(run_fd, name, target_fd, name):
        return
    with contextlib.suppress(FileExistsError):
        os.mkdir(_ASIDE, dir_fd=stage_fd)
    with _folder(_ASIDE, stage_fd) as aside_fd:
        assert aside_fd is not None
        _move_new(target_fd, name, aside_fd, name)
        _pause("set-aside")
        _move_new(run_fd, name, target_fd, name)


def _move_users_entries(
    target_fd: int, stage_fd: int, run_fd: int | None, name: str, inode: int, ours: list[str]
) -> None:
    """Move into the new entry ``name`` what of the user's is left in the old one (now in
    the stage): their folders, and what could not be hard-linked."""
    with contextlib.ExitStack() as stack:
        old_fd = None
        if run_fd is not None:
            there = _lstat(run_fd, name)
            if there is not None and there.st_ino != inode:  # exchanged: the old one
                old_fd = stack.enter_context(_folder(name, run_fd))
        if old_fd is None:
            aside_fd = stack.enter_context(_folder(_ASIDE, stage_fd))
            if aside_fd is not None:
                old_fd = stack.enter_context(_folder(name, aside_fd))
        new_fd = stack.enter_context(_folder(name, target_fd))
        if old_fd is None or new_fd is None:
            return
        for child in os.listdir(old_fd):
            if _ours(ours, f"{name}/{child}") or _lstat(new_fd, child) is not None:
                continue
            _move_new(old_fd, child, new_fd, child)
