"""The built-in example, shipped inside the package: a 5-DOF loader crane and its task."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from hydrotraj.errors import InputError
from hydrotraj.files.atomic import write_text_atomically

EXAMPLE = "loader_crane"
MACHINE_SOURCE = "example machine.yaml"
TASK_SOURCE = "example task.yaml"


def example_text(name: str) -> str:
    """Text of the built-in example's ``machine.yaml`` or ``task.yaml``."""
    return resources.files("hydrotraj").joinpath(f"examples/{EXAMPLE}/{name}").read_text("utf-8")


LOAD_SENSING = "machine_load_sensing.yaml"
"""The example crane with load-sensing circuits, written beside the others."""


def write_example(folder: Path, force: bool = False) -> list[Path]:
    """Write the example's ``machine.yaml``, ``task.yaml``, ``study.yaml`` (a small sweep
    of load mass × duration) and :data:`LOAD_SENSING` (the same crane with load-sensing
    circuits) into ``folder``; returns the first three's paths in that order.

    Each file is written at once (:func:`~hydrotraj.files.atomic.write_text_atomically`).
    Existing files are replaced only with ``force``.

    Raises:
        InputError: the files exist (without ``force``), or the folder cannot be written.
    """
    names = ("machine.yaml", "task.yaml", "study.yaml", LOAD_SENSING)
    targets = [folder / name for name in names]
    existing = [str(p) for p in targets if p.exists() or p.is_symlink()]
    if existing and not force:
        raise InputError(
            str(folder),
            "--write",
            f"{', '.join(existing)} exist already; pass --force to overwrite",
        )
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for path in targets:
            write_text_atomically(path, example_text(path.name))
    except OSError as err:
        raise InputError(
            str(folder), "--write", f"cannot write there ({err.strerror or err})"
        ) from None
    return targets[:3]
