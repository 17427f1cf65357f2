"""Writing a file at once: a fresh temporary file beside it, renamed over it.

A reader (or a killed run) sees the old file or the new one, never half a file. The
temporary file is created exclusively (a planted file or link at a predictable name is never
followed) and gets the permissions ``open`` would give: the replaced file's, else 0666 less
the umask (``mkstemp``'s own are 0600).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


def write_text_atomically(target: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``target`` at once.

    Raises:
        OSError: the folder cannot be written.
    """
    folder = target.parent if str(target.parent) else Path(".")
    fd, temporary = tempfile.mkstemp(prefix=f".{target.name}.", dir=folder)
    try:
        os.fchmod(fd, _mode_for(target))
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def _mode_for(target: Path) -> int:
    try:
        return target.stat().st_mode & 0o777
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask
