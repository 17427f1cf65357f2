"""Two kinds of error: a stage's own complaint, and the one paragraph a user sees for bad input.

Stages below ``files/`` know nothing of file names; they raise :class:`DomainError` (or a
subclass) saying where, relative to what they were given (``path[1]``, ``masters.boom``,
``actuators.lift_cylinder.bore``). Only the edges (``files/``, ``api``, ``cli``) turn it into
an :class:`InputError` that names the file and the field.
"""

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


def join_fields(prefix: str, field: str) -> str:
    """``('couplings[0]', 'masters.boom')`` -> ``'couplings[0].masters.boom'`` (either may be
    empty)."""
    if not prefix or not field:
        return prefix or field
    return f"{prefix}{field}" if field.startswith("[") else f"{prefix}.{field}"


class DomainError(ValueError):
    """A problem a stage found in what it was given.

    Attributes:
        field: where, relative to the stage's input (``path[1]``, ``masters.boom``); may be empty.
        problem: what was found and what was expected.
    """

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}" if field else problem)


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

    @classmethod
    def from_domain(cls, source: str, err: DomainError, prefix: str = "") -> InputError:
        """The edge's view of a stage's error: ``prefix`` places its field in the file."""
        return cls(source, join_fields(prefix, err.field), err.problem)
