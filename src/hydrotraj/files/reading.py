"""Reading input files: safe YAML that refuses repeated keys, and plain text, with errors that
name the file (and the line and column for YAML).

Every input is bounded before it can cost much: a file is read only if it is a regular file
of at most :data:`MAX_FILE_BYTES` (no FIFO, device or ``/dev/zero``), and parsed YAML is
refused if it nests deeper than :data:`MAX_DEPTH` or holds more than :data:`MAX_NODES` values
counted as they would be expanded (an alias counts each time it is used: a few kB of nested
aliases would otherwise expand to gigabytes in validation or in a message).

A path can name any file (``machine: /etc/shadow``, a private key), so an error about a file
that is not one of hydrotraj's never quotes what it holds: a parse error gives the line and
column and what YAML expected, never the text there; a mapping none of whose keys is a field
of the kind of file expected is refused as not such a file (:func:`refuse_unrecognised`);
and a key is quoted only where it reads as a field's name (:func:`field_name`).
"""

from __future__ import annotations

import difflib
import os
import re
import stat
from collections.abc import Collection
from pathlib import Path
from typing import Any

import yaml

from hydrotraj.errors import InputError
from hydrotraj.files.provenance import InputFile, input_file
from hydrotraj.text import shown

MAX_FILE_BYTES = 4_000_000
"""Largest input file read (4 MB); a machine or task file is a few kB."""
MAX_NODES = 1_000_000
"""Most values (mappings, lists and scalars, aliases expanded) a parsed file may hold."""
MAX_DEPTH = 64
"""Deepest nesting of mappings and lists a parsed file may have."""


class _UniqueKeyLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """The safe loader (libyaml's when present) that refuses a key given twice in a mapping."""


_MERGE_TAG = "tag:yaml.org,2002:merge"


def _mapping_without_repeats(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict:
    # Merge keys (`<<: *anchor`) are left to construct_mapping, which flattens them and lets
    # the mapping's own keys override merged ones, as YAML intends.
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == _MERGE_TAG:
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            repeated = key in seen
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "found a list or mapping where a key was expected", key_node.start_mark
            ) from None
        if repeated:
            name = field_name(key)
            which = "a key" if name is None else f"the key '{name}'"
            raise yaml.constructor.ConstructorError(
                None, None, f"{which} is given twice", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_repeats
)


def parse_yaml(text: str, source: str) -> dict[str, Any]:
    """Parse YAML text that must hold a mapping; errors name the line and column."""
    if len(text) > MAX_FILE_BYTES:
        raise InputError(source, "", f"is larger than {MAX_FILE_BYTES / 1e6:g} MB")
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise InputError(source, where, f"not valid YAML ({_yaml_problem(err)})") from None
    except RecursionError:
        raise InputError(source, "", f"nests deeper than {MAX_DEPTH} levels") from None
    except (ValueError, KeyError, AttributeError, TypeError) as err:
        # A tagged scalar its constructor cannot read (``!!int SECRET``, ``!!bool x``,
        # ``!!timestamp x``): PyYAML's own message quotes the value, or is a bare KeyError.
        problem = f"holds a value that cannot be read: {_value_problem(err)}"
        raise InputError(source, "", problem) from None
    if not isinstance(data, dict):
        raise InputError(
            source,
            "",
            f"expected a YAML mapping of fields ('name: value' lines) at the top, found "
            f"{_what(data)}",
        )
    check_size(data, source)
    return data


def _yaml_problem(err: yaml.YAMLError) -> str:
    """What PyYAML found wrong, without the file's text: its problem names what it expected
    (``could not find expected ':'``), except a tag's constructor, which quotes the tag."""
    problem = getattr(err, "problem", None)
    if problem is None:  # a ReaderError: a character's code and position, no text
        problem = str(err)
    problem = " ".join(str(problem).split())
    if "constructor for the tag" in problem:
        return "a tag that is not one of YAML's own (!!str, !!int, !!float, !!bool, !!null)"
    return problem[:200]


def _value_problem(err: Exception) -> str:
    if "digits" in str(err):  # an integer of more digits than Python converts
        return "a number of more than 4 300 digits"
    return "a value tagged !!int, !!float, !!bool, !!timestamp or !!map that is not one"


def _what(data: Any) -> str:
    """The kind of a parsed YAML document, in a user's words (never its content)."""
    if data is None:
        return "nothing (an empty file)"
    if isinstance(data, str):
        return "a single text (a YAML scalar)"
    if isinstance(data, bool):
        return "a single true/false value"
    if isinstance(data, int | float):
        return "a single number"
    if isinstance(data, list):
        return "a list"
    return f"a single {type(data).__name__}"


_FIELD_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]{0,63}")
"""What a field's name looks like (as the files' names: ``lift_cylinder``, ``eta_m``)."""


def field_name(key: Any) -> str | None:
    """``key`` as a message may quote it: a string that reads as a field's name; None for
    anything else (a line of a file that is not YAML, with ':' in it, is a key too)."""
    if isinstance(key, str) and _FIELD_NAME.fullmatch(key):
        return key
    return None


def refuse_unrecognised(
    data: dict[Any, Any], fields: Collection[str], kind: str, source: str
) -> None:
    """Refuse a non-empty mapping none of whose top-level keys is one of ``fields`` (the
    fields of a ``kind`` file): it is some other file, and its keys are not quoted, since
    they may be its content (``/etc/shadow`` parses as a mapping of its lines). A key close
    to a field's name is answered with that name only.

    Raises:
        InputError: naming ``source`` and the fields a ``kind`` file has.
    """
    if not data or any(isinstance(key, str) and key in fields for key in data):
        return
    names = [name for name in map(field_name, data) if name is not None]
    close = {
        match
        for name in names
        for match in difflib.get_close_matches(name.lower(), list(fields), n=1, cutoff=0.75)
    }
    hint = f"; did you mean {', '.join(repr(c) for c in sorted(close))}?" if close else ""
    count = f"{len(data)} top-level key{'s' if len(data) != 1 else ''}"
    raise InputError(
        source,
        "",
        f"is not a {kind} file: none of its {count} is a field of one (its fields: "
        f"{', '.join(fields)}){hint}",
    )


def check_size(data: Any, source: str) -> None:
    """Refuse parsed data deeper than MAX_DEPTH or larger than MAX_NODES (aliases expanded),
    and sets (YAML's ``!!set``, a Python set): a position, the fractions or a pump's feeds
    are sequences whose order means something, and a set has none.

    An explicit stack, so neither the depth nor the size can exhaust Python's; the walk stops
    at the first value over a bound, so its cost is bounded too.
    """
    stack: list[tuple[Any, int, str]] = [(data, 0, "")]
    count = 0
    while stack:
        node, depth, field = stack.pop()
        count += 1
        if count > MAX_NODES:
            raise InputError(
                source, "", f"holds more than {MAX_NODES:,} values (are aliases nested?)"
            )
        if depth > MAX_DEPTH:
            raise InputError(source, "", f"nests deeper than {MAX_DEPTH} levels")
        if isinstance(node, dict):
            stack.extend((v, depth + 1, _child(field, k)) for k, v in node.items())
            stack.extend((k, depth + 1, field) for k in node if isinstance(k, tuple))
        elif isinstance(node, list | tuple):
            stack.extend((v, depth + 1, f"{field}[{i}]") for i, v in enumerate(node))
        elif isinstance(node, set | frozenset):
            raise InputError(
                source, field, "expected a list, found a set: a set has no order, and the "
                "order of these values means something"
            )  # fmt: skip


def _child(field: str, key: Any) -> str:
    # A key that is no name may be a line of a file that is not YAML: not quoted.
    name = (field_name(key) or "…") if isinstance(key, str) else shown(key)
    return f"{field}.{name}" if field else str(name)


def read_text(path: Path) -> str:
    """The file's text (UTF-8), if it is a regular file of at most MAX_FILE_BYTES.

    A missing, unreadable, special (FIFO, device) or too large file is an InputError; nothing
    is read from a file before it is known to be regular.
    """
    return decode_text(read_bytes(path), path)


def read_input(path: str | Path, role: str) -> tuple[str, InputFile]:
    """The file's text (as :func:`read_text`) and its record: the path as given, the size
    and the SHA-256 of exactly the bytes decoded, so a report names what was parsed."""
    raw = read_bytes(path)
    return decode_text(raw, path), input_file(role, str(path), raw)


def read_bytes(path: str | Path, limit: int = MAX_FILE_BYTES) -> bytes:
    """The file's bytes, if it is a regular file of at most ``limit`` bytes (InputError
    otherwise, see :func:`read_text`)."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError(str(path), "", "file not found") from None
    except OSError as err:
        raise InputError(str(path), "", f"cannot be read ({err.strerror or err})") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(str(path), "", "is a folder, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(str(path), "", "is not a regular file (a FIFO, a device or a socket)")
    if info.st_size > limit:
        raise InputError(
            str(path), "", f"is {info.st_size / 1e6:.1f} MB; at most {limit / 1e6:g} MB"
        )
    try:
        with open(path, "rb") as handle:
            raw = handle.read(limit + 1)
    except OSError as err:
        raise InputError(str(path), "", f"cannot be read ({err.strerror or err})") from None
    if len(raw) > limit:
        raise InputError(str(path), "", f"is larger than {limit / 1e6:g} MB")
    return raw


def decode_text(raw: bytes, path: str | Path) -> str:
    """``raw`` as UTF-8 text; InputError naming ``path`` if it is not."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(
            str(path), "", f"is not UTF-8 text (byte {err.start} cannot be read)"
        ) from None
