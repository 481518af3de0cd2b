"""Atomic file writes: a reader never sees a half-written file.

Everything agents writes (benchmark tables and plots, training's config.json and
model.zip, the command line's JSON, Markdown, PNG and .npz files) goes through
:func:`ship_env.files.write_atomic` (re-exported here): the bytes go to a temporary
file in the target's directory, which is then renamed over the target, with the
user's umask. Figures and models are rendered to bytes in memory first. A command that
writes a set of files writes it into :class:`ship_env.files.atomic_directory`
(re-exported too), which replaces the output directory as a whole.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from ship_env.files import atomic_directory, write_atomic

__all__ = ["atomic_directory", "save_figure_atomic", "save_model_atomic", "write_atomic"]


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
