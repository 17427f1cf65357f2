"""Writing a machine or task file that hydrotraj changed (``--write-task``,
``--write-machine``): the original file's content with some fields replaced.

The original is read as any input (bounded, safe YAML), the fields are set by their file
paths (``timing.fractions``, ``actuators[0].bore``), and the result is written to a fresh
temporary file beside the target and renamed over it, so a reader never sees half a file.
The YAML comments of the original are not kept (PyYAML drops them); a header says what was
changed and from what. Paths of files the original refers to (a URDF) are rewritten
relative to the new file's folder.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

from hydrotraj.errors import InputError
from hydrotraj.files import examples
from hydrotraj.files.atomic import write_text_atomically
from hydrotraj.files.reading import parse_yaml, read_text

_STEP = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?")


def original_text(path: Path | None, which: str) -> tuple[str, Path | None]:
    """The text of a machine or task file (``which``: ``machine.yaml`` / ``task.yaml``; the
    built-in example's when ``path`` is None) and its folder."""
    if path is None:
        return examples.example_text(which), None
    return read_text(path), path.resolve().parent


def set_field(data: dict, field: str, value: Any) -> None:
    """Set ``data`` at a file path such as ``timing.durations`` or ``actuators[0].bore``."""
    node: Any = data
    steps = field.split(".")
    for i, step in enumerate(steps):
        match = _STEP.fullmatch(step)
        if match is None:
            raise ValueError(f"not a file field: {field!r}")
        key, index = match.group(1), match.group(2)
        last = i == len(steps) - 1
        if index is None:
            if last:
                node[key] = value
            else:
                node = node.setdefault(key, {})
        else:
            if last:
                node[key][int(index)] = value
            else:
                node = node[key][int(index)]


def edited_text(
    text: str, source: str, edits: dict[str, Any], header: str, base: Path | None, target: Path
) -> str:
    """The file ``text`` with ``edits`` applied, as YAML, under a comment ``header``; a URDF
    path is made relative to ``target``'s folder."""
    data = parse_yaml(text, source)
    for field, value in edits.items():
        set_field(data, field, value)
    urdf = data.get("urdf")
    if base is not None and isinstance(urdf, dict) and isinstance(urdf.get("file"), str):
        referred = (base / urdf["file"]).resolve()
        urdf["file"] = os.path.relpath(referred, target.resolve().parent)
    body = yaml.safe_dump(
        data, sort_keys=False, allow_unicode=True, width=100, default_flow_style=None
    )
    comment = "".join(f"# {line}\n" for line in header.splitlines())
    return comment + body


def check_new_file(target: Path, option: str, force: bool = False) -> None:
    """Refuse at once a file that could not be written, before any work: it exists (without
    ``force``) or is a folder, its folder is missing or a file, or cannot be written.

    Raises:
        InputError: naming ``target`` and ``option`` (the command-line option that gave it).
    """
    if target.is_dir():
        raise InputError(str(target), option, "is a folder; give the name of a file")
    if (target.exists() or target.is_symlink()) and not force:
        raise InputError(str(target), option, "exists already; pass --force to overwrite it")
    folder = target.parent
    if not folder.exists():
        raise InputError(str(target), option, f"its folder {folder} does not exist")
    if not folder.is_dir():
        raise InputError(str(target), option, f"{folder} is a file, not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(str(target), option, f"cannot write there ({folder}: permission denied)")


def write_new_file(target: Path, text: str, option: str, force: bool = False) -> None:
    """Write ``text`` to ``target`` at once (a temporary file renamed over it).

    Raises:
        InputError: ``target`` exists (without ``force``) or cannot be written; ``option``
            names the command-line option that gave it.
    """
    if (target.exists() or target.is_symlink()) and not force:
        raise InputError(str(target), option, "exists already; pass --force to overwrite it")
    try:
        write_text_atomically(target, text)
    except OSError as err:
        raise InputError(
            str(target), option, f"cannot write there ({err.strerror or err})"
        ) from None
