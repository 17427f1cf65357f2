"""Where a case came from: each input file's path, size and SHA-256, and a document of them.

The hash is of exactly the bytes that were parsed (taken when the file is read, never by
reading it again later), so a report can be traced to the files that produced it: the
``sha256`` of a report equals ``sha256sum`` of the file as it was then.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import TYPE_CHECKING

from hydrotraj import __version__

if TYPE_CHECKING:
    from hydrotraj.case import Case

ROLES = ("study", "machine", "urdf", "task", "motion")
"""What an input file is, in the order a report lists them."""
EXAMPLE_PREFIX = "(built-in example) "
"""The path shown for the built-in example's files, which are not on the user's disk."""


@dataclass(frozen=True)
class InputFile:
    """One input file as read.

    Attributes:
        role: ``"study"``, ``"machine"``, ``"urdf"``, ``"task"`` or ``"motion"`` (a motion
            given as a CSV file; :data:`ROLES`).
        path: the path as given (relative paths stay relative), or
            ``"(built-in example) machine.yaml"``.
        sha256: hex SHA-256 of the bytes parsed.
        size_bytes: their number.
    """

    role: str
    path: str
    sha256: str
    size_bytes: int

    def to_dict(self) -> dict[str, str | int]:
        return {
            "role": self.role,
            "path": self.path,
            "sha256": self.sha256,
            "size_bytes": self.size_bytes,
        }


def input_file(role: str, path: str, raw: bytes) -> InputFile:
    """The record of ``raw``, the bytes read from ``path`` and then parsed."""
    if role not in ROLES:
        raise ValueError(f"role must be one of {ROLES}, found {role!r}")
    return InputFile(role, path, hashlib.sha256(raw).hexdigest(), len(raw))


def example_input(role: str, name: str, text: str) -> InputFile:
    """The record of a built-in example's file: the UTF-8 bytes of the text parsed."""
    return input_file(role, f"{EXAMPLE_PREFIX}{name}", text.encode("utf-8"))


def in_order(inputs: tuple[InputFile, ...] | list[InputFile]) -> tuple[InputFile, ...]:
    """``inputs`` by role (a study, the machine, its URDF, the task), in the order read
    within a role."""
    return tuple(sorted(inputs, key=lambda f: ROLES.index(f.role)))


def now_utc() -> str:
    """The current time in ISO 8601, UTC, to the second: ``2025-01-31T14:05:09Z``."""
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def provenance_document(case: Case, created: str | None = None) -> dict:
    """What produced a result: hydrotraj's version, when, the input files and the changes.

    ``{"hydrotraj_version", "created" (ISO 8601 UTC; ``created`` or now), "inputs":
    [{"role", "path", "sha256", "size_bytes"}], "changes": [{"file", "change"}]}``; a case
    not built from files has no inputs.
    """
    return provenance_of(case.inputs, case.changes, created)


def provenance_of(
    inputs: tuple[InputFile, ...],
    changes: tuple[tuple[str, str], ...] = (),
    created: str | None = None,
) -> dict:
    """:func:`provenance_document` of the files read and the changes made, whatever was
    made from them (a case, a load chart)."""
    return {
        "hydrotraj_version": __version__,
        "created": created or now_utc(),
        "inputs": [f.to_dict() for f in inputs],
        "changes": [{"file": file, "change": change} for file, change in changes],
    }
