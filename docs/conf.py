"""Sphinx configuration for the ship-env documentation (``make docs``).

Why Sphinx: it is the scientific-Python standard (numpy, scipy, Gymnasium build their
sites with it); autodoc with numpydoc renders our numpydoc docstrings as they are;
myst-parser renders the Markdown pages that already live in docs/; sphinx-argparse
documents the ``ship-env`` command line from its own parser, so the page cannot drift
from ``--help``.

The build is strict (``make docs`` and tests/test_docs.py pass ``-W --keep-going``): a
broken reference, a missing docstring of a public name or a failing example is an error.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import ship_env  # noqa: E402  (after the path: the source tree, even if not installed)

project = "ship-env"
author = "the ship-env authors"
copyright = "the ship-env authors"
release = version = ship_env.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinxarg.ext",
    "shipenv_docs",  # docs/_ext/shipenv_docs.py: the env pages from the env docstrings
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# tables/: command outputs that pages include; never pages of their own.
exclude_patterns = ["_build", "tables/**"]

# -- Markdown (MyST) --------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "deflist", "dollarmath"]
myst_heading_anchors = 4  # [text](model.md#3-equations-of-motion) links resolve

# -- API reference ------------------------------------------------------------------------
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
numpydoc_show_class_members = False  # members are documented by autodoc below the class
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
# A public class, function, method or property without a docstring (its own or the one
# it inherits) is an error: docs/_ext/shipenv_docs.py checks it.

# Broken references are errors. Names outside our three packages (numpy, gymnasium,
# the standard library, ...) are not documented here: their unresolved type references
# are not errors (there is no network to fetch their inventories).
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(?!(ship_env|predictors|agents)\b).*"),
    (r"py:.*", r".*\._\w+"),  # private names (a base class or an alias in a signature)
]

# -- Examples -----------------------------------------------------------------------------
doctest_global_setup = """
import os
os.environ.setdefault("MPLBACKEND", "Agg")
import numpy as np
import gymnasium as gym
import ship_env
"""
import doctest as _doctest  # noqa: E402

doctest_default_flags = _doctest.ELLIPSIS | _doctest.NORMALIZE_WHITESPACE | _doctest.DONT_ACCEPT_TRUE_FOR_1

# -- HTML ---------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"ship-env {release}"
html_static_path: list[str] = []
html_show_sourcelink = False
