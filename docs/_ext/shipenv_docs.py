"""Sphinx glue for the ship-env docs (docs/conf.py loads it).

- ``% envdoc: ship_env.envs.landing.ShipLandingEnv`` on a line of its own in a Markdown
  page is replaced by that class's docstring (Gymnasium-style Markdown: ``## Description``,
  ``## Action Space``, ..., the Arguments table), with its ``>>>`` examples as
  ``{doctest}`` blocks, so ``make doctest`` runs them. The env pages are the docstrings.
- In the API reference the same classes show their first line and a link to their page
  (their Markdown is not reST), and a name a module re-exports from another of our
  modules is documented once, where it is defined (a link says where it is exported).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from pathlib import Path
from typing import Any

from sphinx.application import Sphinx
from sphinx.util import logging

logger = logging.getLogger(__name__)

OWN_PACKAGES = ("ship_env", "predictors", "agents")
#: Env classes whose docstrings are the env pages: class path -> page.
ENV_PAGES = {
    "ship_env.envs.landing.ShipLandingEnv": "/envs/landing",
    "ship_env.envs.landing.ShipLandingVectorEnv": "/envs/landing",
    "ship_env.envs.crane.CraneTransferEnv": "/envs/crane",
    "ship_env.envs.crane.CraneTransferVectorEnv": "/envs/crane",
}
MARKER = re.compile(r"^% envdoc: (\S+)\s*$", re.M)


def _object(path: str) -> Any:
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


def markdown_docstring(path: str) -> str:
    """The docstring of ``path`` (after its summary line) as MyST, examples as doctest blocks."""
    doc = inspect.cleandoc(_object(path).__doc__ or "")
    _summary, _, body = doc.partition("\n")
    lines, out, in_example = inspect.cleandoc(body).splitlines(), [], False
    for line in lines:
        if line.startswith(">>>") and not in_example:
            out += ["```{doctest}"]
            in_example = True
        elif in_example and not line.strip():
            out += ["```"]
            in_example = False
        out.append(line)
    if in_example:
        out.append("```")
    return "\n".join(out) + "\n"


def _source_read(app: Sphinx, docname: str, source: list[str]) -> None:
    source[0] = MARKER.sub(lambda m: markdown_docstring(m.group(1)), source[0])


#: The module autodoc is documenting now (set when its docstring is processed, which
#: comes before its members are considered).
_current_module: list[str] = [""]


_LITERAL = re.compile(r"(``.+?``|`[^`]+`)")
_TRAILING_UNDERSCORE = re.compile(r"(\w)_(?=[\s*,.;:)\]\"']|$)")


def plain_text_guard(line: str) -> str:
    """Our docstrings are written for ``help()``: ``|x|`` is an absolute value and
    ``ship_*`` a name pattern, not reST substitutions and references. Escape them outside
    inline literals; table rows (``| a | b |``) stay as they are."""
    if line.strip().startswith("|") and line.strip().endswith("|") and line.count("|") > 2:
        return line
    parts = _LITERAL.split(line)
    for i in range(0, len(parts), 2):  # the even parts are outside literals
        parts[i] = _TRAILING_UNDERSCORE.sub(r"\1\\_", parts[i].replace("|", "\\|"))
    return "".join(parts)


def _own(obj: Any) -> bool:
    obj = getattr(obj, "fget", obj)  # a property: its getter
    return (getattr(obj, "__module__", None) or "").split(".")[0] in OWN_PACKAGES


def _process_docstring(app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    if what in ("class", "exception", "function", "method", "property") and _own(obj) and not inspect.getdoc(obj):
        logger.warning("%s %s has no docstring (every public name of the API has one)", what, name,
                       type="shipenv", subtype="missing_docstring")
    lines[:] = [plain_text_guard(line) for line in lines]
    if what == "module":
        _current_module[0] = name
        exported = getattr(obj, "__all__", ())
        elsewhere = [(n, f"{_home(getattr(obj, n, None))}.{n}") for n in exported
                     if _reexported(name, getattr(obj, n, None))]
        if elsewhere:
            links = ", ".join(f":py:obj:`{n} <{target}>`" for n, target in elsewhere)
            lines += ["", f"Also exported here (documented where they are defined): {links}.", ""]
    elif name in ENV_PAGES:
        summary = lines[0] if lines else ""
        lines[:] = [summary, "", f"Spaces, observation layout, rewards, judging and keywords: :doc:`{ENV_PAGES[name]}`."]


def _home(obj: Any) -> str:
    return getattr(obj, "__module__", None) or ""


def _reexported(module: str, obj: Any) -> bool:
    """``obj`` is one of our classes or functions, defined in another module than ``module``."""
    home = _home(obj)
    return (inspect.isclass(obj) or inspect.isfunction(obj)) and home != module and home.split(".")[0] in OWN_PACKAGES


def _skip_member(app: Sphinx, what: str, name: str, obj: Any, skip: bool, options: Any) -> bool | None:
    if what == "module" and _reexported(_current_module[0], obj):
        return True
    if what in ("class", "exception") and _implements_external(name, obj):
        return True
    return None


def _implements_external(name: str, obj: Any) -> bool:
    """``obj`` is a method without a docstring of its own that implements a method of a base
    class outside our packages (gymnasium.Env.step, VecEnv.reset, ...): it is documented
    there, under the same contract."""
    func = getattr(obj, "fget", obj)
    if getattr(func, "__doc__", None) or not inspect.isfunction(func) or not _own(func):
        return False
    owner_name, _, _ = func.__qualname__.rpartition(".")
    owner = getattr(importlib.import_module(func.__module__), owner_name, None)
    return inspect.isclass(owner) and any(
        name in vars(base) for base in owner.__mro__[1:] if not _own(base) and base is not object)


def _missing_reference(app: Sphinx, env: Any, node: Any, contnode: Any) -> Any:
    """Resolve ``predictors.KalmanPredictor`` (a package's re-export) to where it is documented."""
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    canonical = _canonical(target)
    if canonical is None or canonical == target:
        return None
    return env.get_domain("py").resolve_xref(env, node["refdoc"], app.builder, node["reftype"], canonical, node, contnode)


def _canonical(target: str) -> str | None:
    """``module.Name`` -> the defining module's ``home.Name`` (None: not one of ours)."""
    if target.split(".")[0] not in OWN_PACKAGES:
        return None
    module, _, attr = target.rpartition(".")
    try:
        obj = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError):
        return None
    home, qualname = getattr(obj, "__module__", None), getattr(obj, "__qualname__", None)
    return f"{home}.{qualname}" if home and qualname else None


def api_modules(package: str) -> list[str]:
    """``package`` and its public modules, depth first (no ``_private`` or ``__main__``)."""
    names = [package]
    root = importlib.import_module(package)
    for info in pkgutil.iter_modules(root.__path__):
        if info.name.startswith("_"):
            continue
        child = f"{package}.{info.name}"
        names += api_modules(child) if info.ispkg else [child]
    return names


def _children(name: str, names: list[str]) -> list[str]:
    return [n for n in names if n.rpartition(".")[0] == name]


def write_api_stubs(app: Sphinx) -> None:
    """docs/api/generated/<module>.rst for every public module: ``automodule`` and the
    package's submodules. (autosummary's stubs mistake ``predictors.discretize`` for the
    function the package re-exports under that name; these name modules only.)"""
    out = Path(app.srcdir) / "api" / "generated"
    out.mkdir(parents=True, exist_ok=True)
    names = [n for package in OWN_PACKAGES for n in api_modules(package)]
    wanted = set()
    for name in names:
        text = f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n"
        children = _children(name, names)
        if children:
            text += "\n.. rubric:: Modules\n\n.. toctree::\n   :maxdepth: 1\n\n"
            text += "".join(f"   {child}\n" for child in children)
        path = out / f"{name}.rst"
        wanted.add(path.name)
        if not path.exists() or path.read_text() != text:
            tmp = path.with_suffix(".tmp")
            tmp.write_text(text)
            tmp.replace(path)
    for stale in out.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("builder-inited", write_api_stubs)
    app.connect("source-read", _source_read)
    # Before numpydoc's handler (priority 500): the env classes' Markdown never reaches it.
    app.connect("autodoc-process-docstring", _process_docstring, priority=400)
    app.connect("autodoc-skip-member", _skip_member)
    app.connect("missing-reference", _missing_reference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
