"""A sweep's results on disk: a Parquet dataset written one batch at a time.

``DIR/cases/part-<first case>.parquet`` holds one finished batch, one row per case; it is
written to a hidden temporary file in the same folder and renamed into place, so a part is
complete or absent, whatever kills the sweep. ``DIR/study.json`` identifies the study (its
files and axes) and says what produced it (hydrotraj's version, the date, the machine and
task files' hashes); a folder holding another study's results is refused rather than mixed.
Resuming reads which cases the parts hold and computes only the others.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
from pathlib import Path

from hydrotraj.errors import InputError
from hydrotraj.files.atomic import write_text_atomically
from hydrotraj.files.provenance import provenance_document
from hydrotraj.study.spec import Study


def fingerprint(study: Study, optimal: bool = False) -> dict:
    """What makes two runs the same study: its files' contents, its axes' values and
    whether the time-optimal duration is computed."""
    case = study.case
    axes = [{"path": a.path, "values": list(a.values)} for a in study.axes]
    digest = hashlib.sha256(
        json.dumps(
            {
                "plant": repr(case.plant.layout),
                "params": repr(case.params),
                "task": repr(case.task),
                "axes": axes,
                "optimal": optimal,
            },
            sort_keys=True,
        ).encode()
    ).hexdigest()
    return {"study": study.source, "cases": study.count, "sha256": digest}


RESULT_UNITS = {
    "duration_s": "s",
    "worst_ratio": "",
    "shortest_duration_s": "s",
    "optimal_duration_s": "s",
}
"""The SI unit of each result column with one (the others are names, flags, text)."""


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
    """The result folder of one study (see the module docstring)."""

    def __init__(self, folder: Path, study: Study, optimal: bool = False) -> None:
        self.folder = folder
        self.parts = folder / "cases"
        self.identity = fingerprint(study, optimal)
        # Beside the fingerprint, not in it: the date differs between a run and its resume.
        self.provenance = provenance_document(study.case)
        self.marker = folder / "study.json"
        self.units = column_units(study)
        if folder.exists() and not folder.is_dir():
            raise InputError(str(folder), "--out", "expected a folder, found a file")
        try:
            if self.marker.exists():
                known = json.loads(self.marker.read_text(encoding="utf-8"))
                if known.get("sha256") != self.identity["sha256"]:
                    raise InputError(
                        str(folder),
                        "--out",
                        "holds the results of another study (or of these files before they "
                        "changed); choose another folder or remove it",
                    )
            for stale in self.parts.glob(".part-*"):
                stale.unlink(missing_ok=True)
        except (OSError, ValueError) as err:
            raise InputError(str(folder), "--out", f"cannot use it ({err})") from None

    def _prepare(self) -> None:
        """The folders and the study's fingerprint, written with the first results (so a
        sweep that never starts leaves nothing behind)."""
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
            if not self.marker.exists():
                marker = {**self.identity, "provenance": self.provenance}
                write_text_atomically(self.marker, json.dumps(marker, indent=2) + "\n")
        except OSError as err:
            raise InputError(
                str(self.folder), "--out", f"cannot write there ({err.strerror or err})"
            ) from None

    def done(self) -> set[int]:
        """The case numbers the finished parts hold."""
        import pyarrow.parquet as pq

        numbers: set[int] = set()
        for part in sorted(self.parts.glob("part-*.parquet")):
            try:
                numbers.update(pq.read_table(part, columns=["case"]).column("case").to_pylist())
            except (OSError, ValueError) as err:
                raise InputError(
                    str(part),
                    "",
                    f"is damaged ({err}); remove it and its cases are computed again",
                ) from None
        return numbers

    def write(self, rows: list[dict]) -> Path:
        """One finished batch as a part, complete or not at all."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        self._prepare()
        first = min(row["case"] for row in rows)
        target = self.parts / f"part-{first:08d}.parquet"
        fd, temporary = tempfile.mkstemp(prefix=".part-", dir=self.parts)
        os.close(fd)
        try:
            pq.write_table(with_units(pa.Table.from_pylist(rows), self.units), temporary)
            os.replace(temporary, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
            raise
        return target

    def frame(self):
        """Every finished case as a pandas DataFrame, ordered by case number."""
        import pandas as pd

        parts = sorted(self.parts.glob("part-*.parquet"))
        if not parts:
            return pd.DataFrame()
        frame = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
        return frame.sort_values("case", ignore_index=True)


def with_units(table, units: dict[str, str]):
    """The pyarrow table with each column's SI unit in its field's metadata (``unit``) and
    all of them in the schema's (``hydrotraj.units``, JSON), for readers of the Parquet."""
    import pyarrow as pa

    fields = [
        field.with_metadata({"unit": units[field.name]}) if field.name in units else field
        for field in table.schema
    ]
    known = {name: unit for name, unit in units.items() if name in table.schema.names}
    schema = pa.schema(fields, metadata={"hydrotraj.units": json.dumps(known)})
    return table.cast(schema)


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
