"""Sphinx configuration of resetlab's documentation site (``make docs``).

Built strictly: ``make docs`` runs ``sphinx -W --keep-going -n`` (every warning an error,
every unresolved reference a warning), on every core (``-j auto``: the same pages as one
process writes; every local extension declares itself safe for it), offline (no intersphinx:
nothing is fetched at build time, and the pages load nothing from the network, formulas
included: they are MathML).

Before Sphinx reads its sources this file writes what the site is built from (each part a
build product, git-ignored in ``docs/.gitignore``):

- ``api/_generated/``: one page per public module and per class, exception and function of
  :mod:`resetlab` and :mod:`resetlab.paper` (``_ext/resetlab_api.py``, numpydoc renders the
  docstrings);
- ``gallery/_notebooks/``: the executed notebooks of the last ``make all``, from
  ``$RESETLAB_DOCS_NOTEBOOKS`` (default ``<root>/build/notebooks``), which myst-nb renders as
  they ran (``nb_execution_mode = "off"``);
- ``_extra/report/``: the reproduction report (``$RESETLAB_DOCS_REPORT``, default
  ``report/`` beside the notebooks' folder), copied to the site's ``report/`` by
  ``html_extra_path`` and linked from the gallery.

A missing notebook or report stops the build in one line: ``run make all first``.

The local extensions (``_ext/``): ``resetlab_api`` (the API pages; a reference to a name where
it is re-exported or imported, ``resetlab.ResetLoop``, resolves to its definition's page),
``resetlab_external`` (a reference to another project's name, ``scipy.optimize.least_squares``
or a base class ``argparse.ArgumentParser``, becomes a link to that project's documentation,
made offline from its URL scheme), ``resetlab_mathml`` (formulas as MathML),
``resetlab_numpydoc`` (numpydoc's docstring template compiled once per build, not once per
docstring) and ``resetlab_strict`` (after a build with warnings the next one rereads every
page, so that an incremental build cannot pass them). No ``nitpick_ignore``: nothing is left
unresolved on purpose, and a name that resolves nowhere, of this project or another, fails the
build.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The checkout (its notebooks/ and build/); RESETLAB_ROOT names another, as for the library.
ROOT = Path(os.environ.get("RESETLAB_ROOT") or HERE.parent).resolve()
sys.path.insert(0, str(HERE / "_ext"))

import resetlab_api  # noqa: E402
import resetlab_gallery  # noqa: E402

import resetlab  # noqa: E402

try:
    NOTEBOOKS, REPORT = resetlab_gallery.stage(ROOT, HERE)
except resetlab_gallery.MissingBuild as exc:
    # one line on stderr and exit 2, not Sphinx's configuration-error traceback
    print(exc, file=sys.stderr)
    sys.stderr.flush()
    os._exit(2)
resetlab_api.write_pages(HERE)

# -- project ------------------------------------------------------------------------------------
project = "resetlab"
author = "the resetlab authors"
copyright = "2026, the resetlab authors"
release = version = resetlab.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "resetlab_numpydoc",
    "myst_nb",
    "resetlab_api",
    "resetlab_external",
    "resetlab_mathml",
    "resetlab_strict",
]
exclude_patterns = ["_build", "_ext", "**.ipynb_checkpoints"]
root_doc = "index"
nitpicky = True  # make docs passes -n too; set here so that any sphinx call is as strict

# -- the API reference (autodoc, autosummary tables, numpydoc) ----------------------------------
autosummary_generate = False  # the pages are written above (resetlab_api)
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # numpydoc's Parameters give each type in words, with its unit
autodoc_class_signature = "mixed"
autodoc_inherit_docstrings = False
add_module_names = False
numpydoc_show_class_members = True
numpydoc_show_inherited_class_members = resetlab_api.show_inherited()
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_attributes_as_param_list = True
# The docstrings write a magnitude as |S|, which reST reads as a substitution: these make it
# text again (a new one in a docstring is an error of the strict build: add it here).
rst_prolog = "\n".join(f".. |{name}| replace:: \\|{name}\\|" for name in ("S", "S_er", "S_er,1"))


# -- MyST and myst-nb ---------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "off"  # the notebooks are shown as make all ran them
nb_render_markdown_format = "myst"  # the notebooks' formatted prose (text/markdown outputs)
nb_merge_streams = True

# -- HTML ---------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"resetlab {release}"
html_static_path = ["_static"]
html_css_files = ["resetlab.css"]
html_extra_path = [str(resetlab_gallery.EXTRA)]  # _extra/report/ -> the site's report/
html_math_renderer = "mathml"
html_copy_source = False
html_show_sourcelink = False
# Search works offline from file://; the result summaries would be fetched from the pages
# (fetch() of a file:// URL, refused by the browser)
html_show_search_summary = False
html_theme_options = {
    "navigation_with_keys": False,
    "collapse_navigation": True,  # the sidebar: the current branch only (hundreds of API pages)
    "show_toc_level": 2,
    "navbar_align": "left",
    "header_links_before_dropdown": 6,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"index": [], "getting-started": []}
html_context = {"default_mode": "light"}  # else the theme's script logs an error on a first visit
# a page's contents list "open_loop()", not "ResetLoop.open_loop()"
toc_object_entries_show_parents = "hide"
