"""Atomic file writes: a reader never sees a half-written file.

Every file the project writes (vessel databases, benchmark tables and plots, training's
config.json and model.zip, the command line's outputs) goes through
:func:`write_atomic`: the bytes go to a temporary file in the target's directory, which
is then renamed over the target (``os.replace``, atomic on one file system).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_atomic"]


def write_atomic(path: Path | str, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename.

    Parameters
    ----------
    path
        The file to write; its directory is created if missing.
    data
        The contents: bytes are written as they are, text in the locale's encoding.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
