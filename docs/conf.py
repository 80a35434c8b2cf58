"""Sphinx configuration of the wheelset documentation.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``.
The notebooks are copied from ``../notebooks``; where ``build/notebooks``
holds executed copies (written by ``tests/test_notebooks.py``) those are
used, otherwise they are executed here.
"""
from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

import wheelset  # noqa: E402

project = "wheelset"
author = "the wheelset developers"
copyright = "2026, the wheelset developers"
release = version = wheelset.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
]
myst_enable_extensions = ["dollarmath", "amsmath"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "images/README*", "**.ipynb_checkpoints"]
html_theme = "pydata_sphinx_theme"
html_title = f"wheelset {version}"
html_theme_options = {"github_url": None, "navigation_with_keys": False}
html_static_path: list = []

templates_path = ["_templates"]
autosummary_generate = True
autodoc_typehints = "none"          # numpydoc's sections say the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# nitpicky on the package's own references; other libraries' types resolve
# through intersphinx when the inventories are at hand (offline: skipped)
nitpicky = True
nitpick_ignore_regex = [(r"py:.*", r"(?!wheelset\b).*")]
intersphinx_mapping = {}
if os.environ.get("WHEELSET_DOCS_INTERSPHINX"):
    intersphinx_mapping = {
        "python": ("https://docs.python.org/3", None),
        "numpy": ("https://numpy.org/doc/stable", None),
        "scipy": ("https://docs.scipy.org/doc/scipy", None),
        "xarray": ("https://docs.xarray.dev/en/stable", None),
    }

# ---- the notebooks -----------------------------------------------------------
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_mode = "off"
_executed = ROOT / "build" / "notebooks"
_pages = HERE / "notebooks"
_pages.mkdir(exist_ok=True)
_missing = False
for src in sorted((ROOT / "notebooks").glob("*.ipynb")):
    done = _executed / src.name
    use = done if done.exists() and done.stat().st_mtime >= src.stat().st_mtime else src
    _missing |= use is src
    shutil.copyfile(use, _pages / src.name)
if os.environ.get("WHEELSET_DOCS_NO_NOTEBOOKS"):   # a quick build of the rest
    exclude_patterns.append("notebooks/*")
elif _missing:
    nb_execution_mode = "force"   # (executes all of them; the test run writes them faster)
    nb_execution_in_temp = False
