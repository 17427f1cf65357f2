"""Reading input files: safe YAML that refuses repeated keys, and plain text, with errors that
name the file (and the line and column for YAML)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from hydrotraj.errors import InputError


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
            raise yaml.constructor.ConstructorError(
                None, None, f"the key {key!r} is given twice", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_repeats
)


def parse_yaml(text: str, source: str) -> dict[str, Any]:
    """Parse YAML text that must hold a mapping; errors name the line and column."""
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = " ".join(str(getattr(err, "problem", None) or err).split())
        raise InputError(source, where, f"not valid YAML ({problem})") from None
    if not isinstance(data, dict):
        raise InputError(
            source, "", f"expected a YAML mapping at the top, found {type(data).__name__}"
        )
    return data


def read_text(path: Path) -> str:
    """The file's text (UTF-8); a missing or unreadable file is an InputError."""
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "", "file not found") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(path), "", f"cannot be read ({err})") from None
