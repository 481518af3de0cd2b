"""What every test file shares: a headless plot backend, the repository root, child-process settings.

The suite runs with ``make test`` (two pytest workers, one BLAS thread each); these
defaults also make a plain ``pytest`` from the repository root behave the same way.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

# Before anything imports matplotlib: tests never open windows.
os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def repo_root() -> Path:
    """The repository's root folder."""
    return ROOT


@pytest.fixture
def child_env() -> dict[str, str]:
    """Environment for a child Python process: this checkout first on the path, headless plots."""
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    return {**os.environ, "PYTHONPATH": path, "MPLBACKEND": "Agg"}


@pytest.fixture
def python() -> str:
    """The interpreter running the tests (use it for child processes, not ``python`` on PATH)."""
    return sys.executable


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator: tests that draw must be reproducible."""
    return np.random.default_rng(20261215)
