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

# Equations render offline from Debian's MathJax 2 (libjs-mathjax, which .ci/run installs):
# the parts the TeX input and CommonHTML output need are copied beside the pages, so the site
# reads without a network. Without that package the pages point at MathJax's CDN instead.
MATHJAX = pathlib.Path("/usr/share/javascript/mathjax")
if (MATHJAX / "MathJax.js").is_file():
    mathjax_path = "mathjax/MathJax.js?config=TeX-AMS_CHTML"
    # MyST marks its pages' roots tex2jax_ignore and its math "math": MathJax 2 must process those.
    mathjax2_config = {"tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]],
                                   "processClass": "math|tex2jax_process|mathjax_process",
                                   "ignoreClass": "tex2jax_ignore|mathjax_ignore"}}
    myst_update_mathjax = False  # its settings are MathJax 3's


def _copy_mathjax(app, exception):
    import shutil

    if exception is not None or app.builder.format != "html" or not (MATHJAX / "MathJax.js").is_file():
        return
    target = pathlib.Path(app.outdir) / "_static" / "mathjax"
    wanted = ("MathJax.js", "config/TeX-AMS_CHTML.js", "extensions", "jax/input/TeX", "jax/output/CommonHTML",
              "jax/element", "fonts/HTML-CSS/TeX/woff", "localization/en")
    for part in wanted:
        source, copy = MATHJAX / part, target / part
        copy.parent.mkdir(parents=True, exist_ok=True)
        if source.is_dir():
            shutil.copytree(source, copy, dirs_exist_ok=True)
        else:
            shutil.copy2(source, copy)


def setup(app):
    app.connect("build-finished", _copy_mathjax)
