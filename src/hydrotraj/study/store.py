"""A sweep's results on disk: a Parquet dataset written one batch at a time.

``DIR/cases/part-<first case>.parquet`` holds one finished batch, one row per case; it is
written to a hidden temporary file in the same folder and renamed into place, so a part is
complete or absent, whatever kills the sweep. ``DIR/study.json`` holds the study's
fingerprint (:mod:`hydrotraj.study.identity`: what decides the rows, each part hashed on its
own) and says what produced it (hydrotraj's version, the date, the input files' hashes).

Rows are accepted only from parts that belong to this study: each part carries the study's
fingerprint in its Parquet metadata, has this study's columns, and holds case numbers of
this study (0 ≤ case < count), none of them in another part. Anything else in ``cases/``
(a part of another study or of another program, a damaged file, a link, a stray file) is
refused with its name, never mixed in; so are parts without a ``study.json`` beside them.
Resuming computes the cases no part holds. Symbolic links are never followed inside the
folder: ``cases``, ``study.json`` and the parts must be what they look like.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import stat
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from hydrotraj.errors import InputError
from hydrotraj.files.atomic import write_text_atomically
from hydrotraj.files.provenance import provenance_document
from hydrotraj.physics.energy import LOSS_KINDS
from hydrotraj.study.identity import identity, what_changed
from hydrotraj.study.spec import Study

METADATA_KEY = b"hydrotraj.study"
"""In each part's Parquet metadata: the fingerprint of the study it belongs to."""
PART = re.compile(r"part-\d{8,}\.parquet")
TEMPORARY_PREFIX = ".part-"
MARKER_BYTES = 4_000_000
"""A study.json larger than this is not one hydrotraj wrote."""
PAUSE_ENV = "HYDROTRAJ_TEST_PAUSE"
"""Test hook: ``part-staged`` pauses a sweep with a part written but not yet in place (so a
test can start a second sweep, or kill this one, there); unset in normal use."""

VERDICT_COLUMNS = (
    ("feasible", "bool"),
    ("worst_ratio", "float64"),
    ("worst_component", "string"),
    ("worst_limit", "string"),
    ("shortest_duration_s", "float64"),
    ("shortest_reason", "string"),
    ("error", "string"),
)
"""The check's answer in a row, after the case number and its values."""
ENERGY_COLUMNS = (
    "pump_energy_kj",
    "actuator_work_kj",
    *(f"loss_{kind}_kj" for kind in LOSS_KINDS),
    "potential_energy_kj",
    "achieved_duration_s",
)
"""The energy columns of a row (kJ), after the verdict's: the pumps' shaft energy, the work
on the actuators, each kind of loss, the change of potential energy; and the achieved cycle
time where a load-sensing pump saturates (s; NaN where the motion is as commanded)."""


def row_columns(study: Study, optimal: bool = False) -> list[tuple[str, str]]:
    """The columns of a study's rows and their Arrow types: ``case``, each axis's columns,
    ``duration_s``, the verdict's, the energy's, and with ``optimal``
    ``optimal_duration_s``."""
    columns = [("case", "int64")]
    for axis in study.axes:
        columns += [(name, "float64") for name in axis.columns]
    if "duration_s" not in {name for name, _ in columns}:
        columns.append(("duration_s", "float64"))
    columns += list(VERDICT_COLUMNS)
    columns += [(name, "float64") for name in ENERGY_COLUMNS]
    if optimal:
        columns.append(("optimal_duration_s", "float64"))
    return columns


RESULT_UNITS = {
    "duration_s": "s",
    "worst_ratio": "",
    "shortest_duration_s": "s",
    "optimal_duration_s": "s",
    **{name: "kJ" for name in ENERGY_COLUMNS if name.endswith("_kj")},
    "achieved_duration_s": "s",
}
"""The SI unit of each result column with one (the others are names, flags, text)."""


def _unit_metadata(units: dict[str, str], name: str) -> dict[bytes, bytes] | None:
    return None if name not in units else {b"unit": units[name].encode()}


def column_units(study: Study) -> dict[str, str]:
    """Column -> its SI unit (``""`` for a ratio): the varied values (a parameter's unit
    from the catalogue, m for a position) and the results."""
    from hydrotraj.units import SI_UNITS

    units = dict(RESULT_UNITS)
    for axis in study.axes:
        if axis.target is not None:
            units |= dict.fromkeys(axis.columns, "m")
        elif axis.parameter is not None:
            kind = study.case.params.field(axis.parameter).kind
            units[axis.column] = SI_UNITS.get(kind, "")
    return units


class Store:
    """The result folder of one study (see the module docstring).

    Opening it checks at once, before any case is computed, that the folder can hold this
    study's results: a folder (not a file), ``cases`` a real folder if present, and a
    ``study.json`` of this study if present.

    Raises:
        InputError: naming the folder or the file and what is wrong.
    """

    def __init__(self, folder: Path, study: Study, optimal: bool = False) -> None:
        self.folder = Path(folder)
        self.parts = self.folder / "cases"
        self.count = study.count
        self.identity = identity(study, optimal)
        self.columns = row_columns(study, optimal)
        # Beside the fingerprint, not in it: the date differs between a run and its resume.
        self.provenance = provenance_document(study.case)
        self.source = study.source
        self.marker = self.folder / "study.json"
        self.units = column_units(study)
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(str(self.folder), "--out", "expected a folder, found a file")
        self._check_cases_folder()
        known = self._read_marker()
        if known is not None and known["sha256"] != self.identity["sha256"]:
            raise InputError(
                str(self.folder),
                "--out",
                "holds the results of another study: "
                f"{what_changed(known['decides'], self.identity['decides'])}; choose another "
                "folder, or remove it to start again",
            )

    @property
    def schema(self):
        """The parts' Arrow schema, with this study's fingerprint in its metadata."""
        import pyarrow as pa

        fields = [
            pa.field(name, pa.type_for_alias(kind), metadata=_unit_metadata(self.units, name))
            for name, kind in self.columns
        ]
        known = {name: self.units[name] for name, _ in self.columns if name in self.units}
        metadata = {
            METADATA_KEY: self.identity["sha256"].encode(),
            "hydrotraj.units": json.dumps(known).encode(),
        }
        return pa.schema(fields, metadata=metadata)

    # ----------------------------------------------------------------------------------------
    # The folder

    def _check_cases_folder(self) -> None:
        try:
            status = os.lstat(self.parts)
        except FileNotFoundError:
            return
        except OSError as err:
            raise InputError(str(self.parts), "", f"cannot be read ({err.strerror})") from None
        if stat.S_ISLNK(status.st_mode):
            raise InputError(
                str(self.parts),
                "",
                "is a symbolic link; a sweep writes its parts only into a real folder inside "
                "--out (remove the link, or choose another folder)",
            )
        if not stat.S_ISDIR(status.st_mode):
            raise InputError(
                str(self.parts),
                "",
                "is a file where the sweep's folder of parts must be; move it, or choose "
                "another folder",
            )

    def _read_marker(self) -> dict | None:
        """The fingerprint in ``study.json``, or None when there is none yet."""
        try:
            status = os.lstat(self.marker)
        except FileNotFoundError:
            return None
        except OSError as err:
            raise InputError(str(self.marker), "", f"cannot be read ({err.strerror})") from None
        if not stat.S_ISREG(status.st_mode) or status.st_size > MARKER_BYTES:
            kind = "a symbolic link" if stat.S_ISLNK(status.st_mode) else "not a regular file"
            if stat.S_ISREG(status.st_mode):
                kind = f"{status.st_size:,} bytes"
            raise InputError(
                str(self.marker), "", f"is {kind}, not a study fingerprint hydrotraj wrote"
            )
        try:
            known = json.loads(self.marker.read_bytes().decode("utf-8"))
        except (OSError, ValueError) as err:
            raise InputError(
                str(self.marker),
                "",
                f"is not a study fingerprint hydrotraj wrote ({type(err).__name__}); remove "
                "the folder to start again, or choose another",
            ) from None
        if not (
            isinstance(known, dict)
            and isinstance(known.get("sha256"), str)
            and isinstance(known.get("decides"), dict)
        ):
            found = type(known).__name__ if not isinstance(known, dict) else "other fields"
            raise InputError(
                str(self.marker),
                "",
                "is not a study fingerprint hydrotraj wrote (expected a JSON object with "
                f"'sha256' and 'decides', found {found}); remove the folder to start again, "
                "or choose another",
            )
        return known

    def remove_stale_temporaries(self) -> None:
        """Remove the hidden temporaries of parts a killed sweep never put in place. Only
        for the holder of the folder's lock (:func:`hydrotraj.files.lock.output_lock`):
        another running sweep's temporaries are its parts in flight."""
        with contextlib.suppress(FileNotFoundError):
            for entry in os.scandir(self.parts):
                if entry.name.startswith(TEMPORARY_PREFIX) and entry.is_file(follow_symlinks=False):
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(entry.path)

    def _prepare(self) -> None:
        """The folders and the study's fingerprint, written with the first results (so a
        sweep that never starts leaves nothing behind)."""
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
            self._check_cases_folder()
            if not os.path.lexists(self.marker):
                marker = {
                    "study": self.source,
                    **self.identity,
                    "provenance": self.provenance,
                }
                write_text_atomically(self.marker, json.dumps(marker, indent=2) + "\n")
        except OSError as err:
            raise InputError(
                str(self.folder), "--out", f"cannot write there ({err.strerror or err})"
            ) from None

    # ----------------------------------------------------------------------------------------
    # The parts

    def _part_files(self) -> list[Path]:
        """The parts in ``cases/``, in order; anything else there is refused."""
        try:
            entries = sorted(os.scandir(self.parts), key=lambda e: e.name)
        except FileNotFoundError:
            return []
        except OSError as err:
            raise InputError(str(self.parts), "", f"cannot be read ({err.strerror})") from None
        parts = []
        for entry in entries:
            if entry.name.startswith("."):  # temporaries and hidden files: not in the dataset
                continue
            if not PART.fullmatch(entry.name) or not entry.is_file(follow_symlinks=False):
                kind = "a symbolic link" if entry.is_symlink() else "not a part of a sweep"
                raise InputError(
                    entry.path,
                    "",
                    f"is {kind}; {self.parts} holds only the part-*.parquet files a sweep "
                    "writes: move it out, or choose another folder",
                )
            parts.append(Path(entry.path))
        if parts and not os.path.lexists(self.marker):
            raise InputError(
                str(self.parts),
                "",
                f"holds parts but {self.marker} is missing, so they cannot be told to be "
                "this study's; remove them, or choose another folder",
            )
        return parts

    def _checked_part(self, part: Path, columns: list[str] | None = None):
        """A part's table (``columns`` of it), once its fingerprint and columns are this
        study's."""
        import pyarrow.parquet as pq

        expected = self.schema
        try:
            found = pq.read_schema(part)
            problem = self._schema_problem(found, expected)
            if problem is None:
                return pq.read_table(part, columns=columns)
        except (OSError, ValueError) as err:
            text = " ".join(str(err).split())[:200]
            raise InputError(
                str(part), "", f"is damaged ({text}); remove it and its cases are computed again"
            ) from None
        raise InputError(str(part), "", problem)

    def _schema_problem(self, found, expected) -> str | None:
        mine = self.identity["sha256"]
        theirs = (found.metadata or {}).get(METADATA_KEY)
        if theirs is None:
            return (
                "has no study fingerprint in its metadata: it was not written by this "
                "version of hydrotraj sweep; remove it, or choose another folder"
            )
        if theirs.decode("utf-8", "replace") != mine:
            return (
                f"belongs to another study (fingerprint {theirs[:8].decode('ascii', 'replace')}"
                f"…, this study's {mine[:8]}…); remove it, or choose another folder"
            )
        if not found.remove_metadata().equals(expected.remove_metadata()):
            names = ", ".join(found.names)[:300]
            return (
                f"does not have this study's columns (found {names}; expected "
                f"{', '.join(expected.names)}); remove it, or choose another folder"
            )
        return None

    def _scan(self) -> tuple[list[Path], np.ndarray]:
        """The checked parts and the (C,) mask of the cases they hold."""
        done = np.zeros(self.count, dtype=bool)
        parts = self._part_files()
        for part in parts:
            column = self._checked_part(part, ["case"]).column("case")
            if column.null_count:
                raise InputError(str(part), "", "holds a row without a case number; remove it")
            numbers = column.to_numpy()
            bad = (numbers < 0) | (numbers >= self.count)
            if bad.any():
                raise InputError(
                    str(part),
                    "",
                    f"holds case {int(numbers[bad][0])}, which this study of "
                    f"{self.count:,} cases does not have (0 … {self.count - 1:,}); remove it",
                )
            repeated = done[numbers] | _repeats(numbers)
            if repeated.any():
                raise InputError(
                    str(part),
                    "",
                    f"holds case {int(numbers[repeated][0])} again (another part, or this "
                    "one, holds it already); remove the parts that repeat cases",
                )
            done[numbers] = True
        return parts, done

    def done_mask(self) -> np.ndarray:
        """(C,) bool: the cases the finished parts hold.

        Raises:
            InputError: anything in ``cases/`` that is not a part of this study.
        """
        return self._scan()[1]

    def done(self) -> set[int]:
        """The case numbers the finished parts hold (see :meth:`done_mask`)."""
        return {int(n) for n in np.flatnonzero(self.done_mask())}

    def write(self, rows: list[dict]) -> Path:
        """One finished batch as a part, complete or not at all, with the permissions the
        rest of the output gets (0666 less the umask)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        self._prepare()
        first = min(row["case"] for row in rows)
        target = self.parts / f"part-{first:08d}.parquet"
        temporary = _new_temporary(self.parts)
        try:
            pq.write_table(pa.Table.from_pylist(rows, schema=self.schema), temporary)
            _pause("part-staged")
            os.replace(temporary, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
            raise
        return target

    def frame(self):
        """Every finished case as a pandas DataFrame, ordered by case number.

        Raises:
            InputError: as :meth:`done_mask`.
        """
        import pyarrow as pa

        parts, _ = self._scan()
        tables = [self._checked_part(part) for part in parts]
        table = pa.concat_tables(tables) if tables else self.schema.empty_table()
        return table.to_pandas().sort_values("case", ignore_index=True)


def _repeats(numbers: np.ndarray) -> np.ndarray:
    """(B,) bool: the case numbers that already came earlier in ``numbers``."""
    seen = np.zeros(len(numbers), dtype=bool)
    _, first = np.unique(numbers, return_index=True)
    seen[first] = True
    return ~seen


def _new_temporary(folder: Path) -> Path:
    """A fresh hidden file in ``folder``, created exclusively with mode 0666 less the umask
    (what ``open`` gives any output file; ``mkstemp`` would give 0600)."""
    for _ in range(100):
        path = folder / f"{TEMPORARY_PREFIX}{secrets.token_hex(8)}"
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return path
    raise FileExistsError(f"no free temporary name in {folder}")


def _pause(step: str) -> None:
    if os.environ.get(PAUSE_ENV) == step:
        sys.stderr.write(f"paused at {step}\n")
        sys.stderr.flush()
        time.sleep(120)


def publish_report(folder: Path, render) -> list[Path]:
    """Draw the figures and the report into a hidden folder beside the results, then move
    each into place (a reader never sees half a figure). ``render(folder)`` writes them and
    returns their names."""
    import shutil

    folder.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".report-", dir=folder))
    try:
        names = render(staging)
        for name in names:
            os.replace(staging / name, folder / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [folder / name for name in names]
