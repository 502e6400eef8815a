"""Formulas as MathML, so that the site loads no MathJax (a Sphinx math renderer).

The site works offline, from ``file://``, as the reproduction report does: a formula (a
``{math}`` role or a ``$...$`` of the pages and the notebooks, a docstring's ``:math:``) is
converted to MathML at build time by the report's converter,
:func:`resetlab.paper.report_math.tex_to_html` (latex2mathml), which Chromium, Firefox and
Safari render natively. A formula it cannot convert is a warning naming it (an error in the
strict build). ``_static/resetlab.css`` names the math fonts, as the report's notebook pages do.
"""

from __future__ import annotations

import html

from docutils import nodes
from sphinx.util import logging

from resetlab.paper.report_math import tex_to_html

logger = logging.getLogger(__name__)


def _mathml(self, node, tex: str, display: bool) -> str:
    try:
        return tex_to_html(tex.strip(), display=display)
    except ValueError as exc:
        logger.warning("%s", exc, location=node)
        return f"<code>{html.escape(tex)}</code>"


def visit_math(self, node) -> None:
    """An inline formula."""
    self.body.append(self.starttag(node, "span", "", CLASS="math notranslate"))
    self.body.append(_mathml(self, node, node.astext(), display=False))
    self.body.append("</span>")
    raise nodes.SkipNode


def visit_math_block(self, node) -> None:
    """A displayed formula (each of a block's blank-line separated parts on its own line)."""
    self.body.append(self.starttag(node, "div", CLASS="math notranslate"))
    if node.get("number"):
        self.body.append(f'<span class="eqno">({node["number"]})</span>')
    for part in node.astext().split("\n\n"):
        if part.strip():
            self.body.append(_mathml(self, node, part, display=True))
    self.body.append("</div>\n")
    raise nodes.SkipNode


def setup(app):
    """Register the renderer ``mathml`` (``html_math_renderer = "mathml"`` selects it)."""
    app.add_html_math_renderer("mathml", (visit_math, None), (visit_math_block, None))
    return {"parallel_read_safe": True, "parallel_write_safe": True}
