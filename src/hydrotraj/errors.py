"""The one error a user sees for bad input: file, field, what was found, what was expected."""

from __future__ import annotations

from collections.abc import Sequence


def format_location(loc: Sequence[str | int]) -> str:
    """``('actuators', 1, 'bore')`` -> ``'actuators[1].bore'``."""
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


class InputError(Exception):
    """Bad input: the CLI prints ``str(err)`` as one paragraph and exits with status 2.

    Attributes:
        source: the file (or other origin) the bad value came from.
        field: YAML path of the field, e.g. ``actuators[1].bore``; empty for the whole file.
        problem: what was found and what was expected.
    """

    def __init__(self, source: str, field: str, problem: str) -> None:
        self.source = source
        self.field = field
        self.problem = problem
        where = f"{source}: {field}" if field else source
        super().__init__(f"{where}: {problem}")
