"""The env classes' docstrings: their examples run, and their Arguments tables list every keyword."""

from __future__ import annotations

import doctest
import inspect
import re

import pytest

from ship_env.envs.crane import CraneTransferEnv, CraneTransferVectorEnv
from ship_env.envs.gym import TaskEnv, TaskVectorEnv
from ship_env.envs.landing import ShipLandingEnv, ShipLandingVectorEnv

ENV_CLASSES = (ShipLandingEnv, ShipLandingVectorEnv, CraneTransferEnv, CraneTransferVectorEnv)
SECTIONS = ("Description", "Action Space", "Observation Space", "Rewards", "Starting State", "Episode End",
            "Arguments", "Version History")


def _section(doc: str, title: str) -> str:
    match = re.search(rf"^\s*## {re.escape(title)}\n(.*?)(?=^\s*## |\Z)", doc, re.M | re.S)
    assert match, f"no '## {title}' section"
    return match.group(1)


def _table_keywords(doc: str) -> list[str]:
    """The first cell of every row of the Arguments table, e.g. `hs` -> hs."""
    rows = re.findall(r"^\s*\| `([a-z_]+)` \|", _section(doc, "Arguments"), re.M)
    assert rows, "the Arguments section has no table rows"
    return rows


def _accepted_keywords(cls: type) -> set[str]:
    """The config's keywords and the constructor's own (render_mode; num_envs, ... for vector envs)."""
    base = TaskVectorEnv if issubclass(cls, TaskVectorEnv) else TaskEnv
    own = {name for name, p in inspect.signature(base.__init__).parameters.items()
           if name != "self" and p.kind is not inspect.Parameter.VAR_KEYWORD}
    return set(cls.config_class.keywords()) | own


@pytest.mark.parametrize("cls", ENV_CLASSES, ids=lambda c: c.__name__)
def test_docstring_examples_run(cls: type) -> None:
    tests = doctest.DocTestFinder(recurse=False).find(cls, cls.__name__, globs={})
    examples = sum(len(t.examples) for t in tests)
    assert examples >= 4, f"{cls.__name__}'s docstring has no example"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in tests:
        runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


@pytest.mark.parametrize("cls", ENV_CLASSES, ids=lambda c: c.__name__)
def test_docstring_has_gymnasium_sections(cls: type) -> None:
    doc = cls.__doc__
    for title in SECTIONS:
        _section(doc, title)
    positions = [doc.index(f"## {t}") for t in SECTIONS]
    assert positions == sorted(positions), "sections out of Gymnasium's order"


@pytest.mark.parametrize("cls", ENV_CLASSES, ids=lambda c: c.__name__)
def test_arguments_table_lists_every_keyword(cls: type) -> None:
    listed = _table_keywords(cls.__doc__)
    assert len(listed) == len(set(listed)), f"keywords listed twice: {sorted(k for k in listed if listed.count(k) > 1)}"
    accepted = _accepted_keywords(cls)
    missing = accepted - set(listed)
    assert not missing, f"{cls.__name__}: keywords missing from the Arguments table: {sorted(missing)}"
    # Rows of vector-only keywords are marked so; everything else the table lists is accepted.
    extra = {k for k in set(listed) - accepted
             if not re.search(rf"\| `{k}` \|[^\n]*vector env only", cls.__doc__)}
    assert not extra, f"{cls.__name__}: the Arguments table lists keywords the env does not take: {sorted(extra)}"


def test_arguments_table_rows_have_four_cells() -> None:
    for cls in ENV_CLASSES:
        for line in _section(cls.__doc__, "Arguments").splitlines():
            if line.strip().startswith("| `"):
                assert line.strip().count(" | ") == 3, f"{cls.__name__}: not name | default | unit | meaning: {line}"
