"""Sphinx configuration of cavein's documentation: ``sphinx-build -W -b html docs docs/_build/html``.

The API pages document the installed package (``pip install '.[docs]'``); nothing is fetched
at build time.
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "_ext"))

import cavein  # noqa: E402

project = "cavein"
author = "the cavein developers"
copyright = "2026, the cavein developers"
release = version = cavein.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "cavein_docs",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections say the types
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False

html_theme = "alabaster"
html_title = f"cavein {release}"
html_theme_options = {"description": "Leakage-induced collapse of segmental shield tunnels",
                      "fixed_sidebar": True}
html_static_path = []
