"""The docs site builds with warnings as errors, its examples pass, and its tables are current.

The build (docs/conf.py) is strict: a broken reference, a public name without a docstring,
a malformed docstring or a missing included table fails it. ``make install`` does not
bring Sphinx; ``make test`` installs the ``docs`` extra first (Makefile). Without it the
build tests skip, except under CI, where a skipped docs build would hide a broken site.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
DOCS_EXTRA = ("sphinx", "myst_parser", "numpydoc", "sphinxarg", "furo")


def _need_docs_extra() -> None:
    missing = [name for name in DOCS_EXTRA if importlib.util.find_spec(name) is None]
    if missing:
        message = f"the docs extra is not installed ({', '.join(missing)}): pip install -e '.[docs]'"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)


def _sphinx(builder: str, out: Path, doctrees: Path, child_env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sphinx", "-b", builder, "-W", "--keep-going", "-q", "-d", str(doctrees),
         str(DOCS), str(out / builder)],
        cwd=ROOT, env={**child_env, "OPENBLAS_NUM_THREADS": "1"}, capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_docs_build_without_warnings_and_examples_pass(tmp_path: Path, child_env: dict[str, str]) -> None:
    _need_docs_extra()
    html = _sphinx("html", tmp_path, tmp_path / "doctrees", child_env)
    assert html.returncode == 0, f"sphinx-build -b html -W failed:\n{html.stderr[-6000:]}"
    assert (tmp_path / "html" / "index.html").is_file()
    for page in ("envs/landing.html", "envs/crane.html", "cli.html", "api/generated/ship_env.envs.gym.html"):
        assert (tmp_path / "html" / page).is_file(), page
    # The env pages are the class docstrings; the command-line page comes from the parser.
    landing = (tmp_path / "html" / "envs" / "landing.html").read_text()
    assert "Observation Space" in landing and "max_relative_velocity" in landing
    assert "--noise-sweep" in (tmp_path / "html" / "cli.html").read_text()
    # The same doctrees: the doctest builder reads nothing again.
    doctest = _sphinx("doctest", tmp_path, tmp_path / "doctrees", child_env)
    output = (tmp_path / "doctest" / "output.txt")
    report = output.read_text() if output.is_file() else doctest.stdout
    assert doctest.returncode == 0, f"make doctest failed:\n{report[-6000:]}\n{doctest.stderr[-3000:]}"
    tests = re.search(r"Doctest summary\n=+\n\s*(\d+) tests?\n\s*0 failures in tests", report)
    assert tests and int(tests.group(1)) >= 20, f"the doctests did not run as they should:\n{report[-3000:]}"


def test_figures_table_lists_every_job() -> None:
    """docs/tables/figures.md (included by docs/figures.md) is the script's own job table."""
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import docs_figures
    finally:
        sys.path.pop(0)
    assert (DOCS / "tables" / "figures.md").read_text() == docs_figures.table_of_jobs(), (
        "docs/tables/figures.md is stale: run python scripts/docs_figures.py --list > docs/tables/figures.md")
    for job in docs_figures.JOBS:
        for name in job.images.values():
            assert (DOCS / "img" / name).is_file(), f"docs/img/{name} missing: make docs-figures"
        for name in job.tables.values():
            assert (DOCS / "tables" / name).is_file(), f"docs/tables/{name} missing: make docs-figures"
