"""The built-in examples, shipped inside the package: a 5-DOF loader crane and its task (the
example every command runs without files), the same crane with a telescopic extension, and a
forestry crane whose tilt cylinder acts through a four-bar linkage."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from hydrotraj.errors import InputError
from hydrotraj.files.atomic import write_text_atomically

EXAMPLE = "loader_crane"
MACHINE_SOURCE = "example machine.yaml"
TASK_SOURCE = "example task.yaml"
LOAD_SENSING = "machine_load_sensing.yaml"
"""The loader crane with load-sensing circuits, written beside the others."""
CRANES = {
    "loader": (EXAMPLE, ("study.yaml", LOAD_SENSING)),
    "extension": ("extension_crane", ()),
    "forestry": ("forestry_crane", ()),
}
"""The examples ``hydrotraj example --write DIR --crane NAME`` writes: folder, and the files
it has beside its machine and task."""


def example_text(name: str, example: str = EXAMPLE) -> str:
    """Text of a built-in example's ``machine.yaml``, ``task.yaml`` or ``study.yaml``."""
    folder = resources.files("hydrotraj").joinpath(f"examples/{example}")
    return folder.joinpath(name).read_text("utf-8")


def write_example(folder: Path, force: bool = False, crane: str = "loader") -> list[Path]:
    """Write an example's ``machine.yaml``, ``task.yaml`` and its extras into ``folder``: the
    loader crane's ``study.yaml`` (a small sweep of load mass × duration) and
    :data:`LOAD_SENSING` (the same crane with load-sensing circuits); returns the paths of
    the machine, the task and, where there is one, the study, in that order.

    Each file is written at once (:func:`~hydrotraj.files.atomic.write_text_atomically`).
    Existing files are replaced only with ``force``.

    Raises:
        InputError: an unknown crane, the files exist (without ``force``), or the folder
            cannot be written.
    """
    if crane not in CRANES:
        raise InputError(
            "--crane", "", f"unknown example '{crane}'; expected one of: {', '.join(CRANES)}"
        )
    example, extras = CRANES[crane]
    names = ["machine.yaml", "task.yaml", *extras]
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
            write_text_atomically(path, example_text(path.name, example))
    except OSError as err:
        raise InputError(
            str(folder), "--write", f"cannot write there ({err.strerror or err})"
        ) from None
    return [path for path in targets if path.name != LOAD_SENSING][:3]
