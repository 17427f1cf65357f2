"""User text in messages and on the terminal: short, and with nothing that acts on a terminal.

Values from input files can be anything: a quoted value is cut short (a 9 GB alias bomb, a
100 000-digit number), and control characters (an escape sequence that moves the cursor and
overwrites the verdict line) are shown as escapes, never sent to the terminal.
"""

from __future__ import annotations

import re
from typing import Any

_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u200b-\u200f\u2028-\u202e\u2066-\u2069]")


def shown(value: Any, limit: int = 40) -> str:
    """A short quoted form of any value for a message: never the whole of a huge one."""
    if isinstance(value, str):
        if len(value) <= limit:
            return repr(value)
        return f"{value[:limit]!r}… ({len(value):,} characters)"
    if isinstance(value, bool | int | float | type(None)):
        text = repr(value)
        return text if len(text) <= limit else text[:limit] + "…"
    if isinstance(value, list | tuple) and len(value) <= 4:  # a position, a centre of mass
        items = [shown(v, limit // 2) for v in value]
        if all(not item.startswith("a ") for item in items):
            return "[" + ", ".join(items) + "]"
    return f"a {type(value).__name__}"


def printable(text: str) -> str:
    """``text`` with control and bidirectional-override characters shown as escapes."""
    return _CONTROL.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), text)
