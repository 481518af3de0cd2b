"""Atomic file writes: a reader never sees a half-written file.

Everything agents writes (benchmark tables and plots, training's config.json and
model.zip, the command line's JSON, Markdown, PNG and .npz files) goes through
:func:`write_atomic`: the bytes go to a temporary file in the target's directory,
which is then renamed over the target (``os.replace``, atomic on one file system).
Figures and models are rendered to bytes in memory first.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["save_figure_atomic", "save_model_atomic", "write_atomic"]


def write_atomic(path: Path, data: bytes | str) -> None:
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


def save_figure_atomic(figure: Any, path: Path, **kwargs: Any) -> None:
    """Save a matplotlib figure atomically, in the format of the path's suffix (PNG without one).

    ``kwargs`` go to ``figure.savefig`` (``dpi=...``).
    """
    buffer = io.BytesIO()
    figure.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", **kwargs)
    write_atomic(Path(path), buffer.getvalue())


def save_model_atomic(model: Any, path: Path) -> None:
    """Save a stable-baselines3 model atomically: ``model.save`` into memory, then :func:`write_atomic`."""
    buffer = io.BytesIO()
    model.save(buffer)
    write_atomic(Path(path), buffer.getvalue())
