"""User text in messages, on the terminal and in HTML: short, and with nothing that acts on a
terminal or reorders a page.

Values from input files can be anything: a quoted value is cut short (a 9 GB alias bomb, a
100 000-digit number), and control characters (an escape sequence that moves the cursor and
overwrites the verdict line) are shown as escapes, never sent to the terminal.
"""

from __future__ import annotations

import re
from typing import Any

_CONTROL = re.compile(
    r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200b-\u200f\u2028-\u202e\u2060-\u2064"
    r"\u2066-\u206f\ufeff\ufff9-\ufffb]"
)
"""Control characters (C0 but tab and newline, DEL, C1) and the invisible formatting ones that
reorder or hide text: bidirectional marks, embeddings, overrides and isolates (U+061C,
U+200E/F, U+202A–U+202E, U+2066–U+2069), zero-width and joiner characters, line and
paragraph separators, the byte-order mark and interlinear annotations."""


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


def html_text(text: object) -> str:
    """User text (a name, a file path, a message that quotes them) for an HTML page: shown as
    on the terminal (:func:`printable`: ``\u202e``, ``\x1b`` as visible escapes, so a bidi
    override cannot reorder the page's text) and escaped (``<``, ``>``, ``&``, quotes). Every
    report page and notebook view puts text through this one function."""
    from html import escape

    return escape(printable(str(text)))
