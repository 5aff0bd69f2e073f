"""Sphinx configuration of the granwave documentation: MyST pages, tutorials executed at build time
(myst-nb, on small samples), the API reference from the docstrings (autodoc, numpydoc style through
napoleon). Build: ``python -m sphinx -W -b html docs docs/_build``."""

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

import granwave  # noqa: E402

project = "granwave"
author = "granwave developers"
release = version = granwave.__version__
copyright = "granwave developers, MIT licence"

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax", "sphinx.ext.viewcode"]
exclude_patterns = ["_build", "jupyter_execute", ".jupyter_cache", "Thumbs.db", ".DS_Store"]
source_suffix = {".md": "myst-nb", ".rst": "restructuredtext"}
root_doc = "index"

# the tutorials run at every build, on small samples, with the engine (a failing cell fails the build)
nb_execution_mode = "force"
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "description"
autodoc_inherit_docstrings = False
napoleon_google_docstring = False
napoleon_numpy_docstring = True

html_theme = "alabaster"
html_title = f"granwave {release}"
html_theme_options = {"description": "Elastic waves in granular materials, simulated and measured", "fixed_sidebar": True}


def _plain_bars(app, what, name, obj, options, lines):
    """The docstrings write absolute values and norms as |x| (plain text for a terminal); reStructuredText
    reads |x| as a substitution. Escape the bars (the docstrings hold no RST tables)."""
    for i, line in enumerate(lines):
        if "|" in line and not line.lstrip().startswith(("+-", "|=")):
            lines[i] = line.replace("|", r"\|")


def setup(app):
    app.connect("autodoc-process-docstring", _plain_bars)
