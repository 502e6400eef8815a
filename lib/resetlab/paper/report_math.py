"""The notebooks' formulas as MathML, for the report's notebook pages, which load no MathJax.

nbconvert's markdown filter keeps a markdown cell's ``$...$`` and ``$$...$$`` as TeX for
MathJax to typeset in the browser; the report's pages load no script (they work offline, from
``file://``), so :func:`math_to_html` (the nbconvert filter ``resetlab_math`` of
``templates/resetlab_notebook``) turns each formula into MathML with latex2mathml, which
Chromium, Firefox and Safari render natively. Every formula of the notebooks the report
renders converts (Greek letters, sub- and superscripts, ``\\frac``, ``\\sum``, ``\\mathcal``,
``\\angle``, ``^\\circ``, spaces such as ``\\,`` and ``\\qquad``); a formula latex2mathml cannot
parse, or a command it does not know (which it would print as raw TeX), is an error naming
the formula. The report's own captions are HTML (``ω<sub>b</sub>``), not TeX.

The browser typesets MathML in a math font, one with an OpenType MATH table; the notebook
template names the usual ones (DejaVu Math TeX Gyre, of Debian's ``fonts-dejavu-extra``, Latin
Modern Math, STIX Two Math, Cambria Math) before the generic ``math``. Without any, Chromium
still draws every formula, but leaves a plain subscript (``msub``) on the baseline.

latex2mathml comes with the paper extra (``pip install 'resetlab[paper]'``) and is imported
on first use: without it, this module imports and a conversion says in one line what to
install.
"""

from __future__ import annotations

import html
import re

from .._extras import require

__all__ = ["tex_to_html", "math_to_html"]

_XMLNS = ' xmlns="http://www.w3.org/1998/Math/MathML"'  # implied by <math> in HTML
_CHARACTER_REFERENCE = re.compile(r"&#x([0-9A-Fa-f]+);")


def tex_to_html(tex: str, display: bool = False) -> str:
    r"""A TeX formula as a MathML ``<math>`` element for an HTML page.

    latex2mathml's MathML, with the characters it writes as references (``&#x003C9;``)
    written out but ``<``, ``>`` and ``&`` (escaped), and without the ``xmlns`` attribute
    that HTML implies.

    Parameters
    ----------
    tex : str
        The formula, without its dollar signs.
    display : bool, default False
        A displayed formula (``$$...$$``: ``display="block"``) rather than one in the text.

    Returns
    -------
    str
        The ``<math>`` element.

    Raises
    ------
    ValueError
        If latex2mathml cannot convert the formula, or keeps a command it does not know as
        raw TeX.
    ImportError
        If latex2mathml is not installed (the paper extra), in one line saying so.

    Examples
    --------
    >>> tex_to_html(r"\omega_b")
    '<math display="inline"><mrow><msub><mi>ω</mi><mi>b</mi></msub></mrow></math>'
    >>> tex_to_html(r"a < b", display=True)
    '<math display="block"><mrow><mi>a</mi><mo>&lt;</mo><mi>b</mi></mrow></math>'
    """
    latex2mathml = require("latex2mathml.converter", "paper", "resetlab.paper.report_math "
                           "writes the notebooks' formulas as MathML with latex2mathml")
    try:
        mathml = latex2mathml.convert(tex, display="block" if display else "inline")
    except Exception as exc:  # latex2mathml's errors share no base class but Exception
        raise ValueError(f"cannot convert the formula ${tex}$ to MathML: "
                         f"{type(exc).__name__} {exc}".rstrip()) from exc
    mathml = _CHARACTER_REFERENCE.sub(
        lambda m: html.escape(chr(int(m.group(1), 16)), quote=False), mathml)
    if "\\" in mathml:
        raise ValueError(f"the formula ${tex}$ has a command latex2mathml does not know: "
                         f"{mathml}")
    return mathml.replace(_XMLNS, "", 1)


# code, preformatted text and every tag (a heading's id attribute repeats its text, formulas
# included) are kept; the formulas of the text between tags are converted
_CODE_OR_MATH = re.compile(r"(<code\b.*?</code>|<pre\b.*?</pre>|<[^<>]*>)|\$\$(.+?)\$\$"
                           r"|(?<![\\$])\$([^$\n]+?)\$", re.S)


def math_to_html(rendered: str) -> str:
    """Rendered markdown (HTML) with its ``$...$`` and ``$$...$$`` formulas as MathML.

    Code spans and blocks, and the tags' attributes, are left as they are. nbconvert's
    markdown filter keeps formulas as TeX (HTML-escaped) for MathJax, which the rendered
    notebooks do not load.

    Parameters
    ----------
    rendered : str
        HTML rendered from markdown.

    Returns
    -------
    str
        The same HTML, each formula the ``<math>`` element of :func:`tex_to_html`
        (``display="block"`` for ``$$...$$``).

    Raises
    ------
    ValueError
        If a formula cannot be converted (:func:`tex_to_html`).

    Examples
    --------
    >>> math_to_html("<p>gain $k_p$, <code>$x$</code></p>")
    '<p>gain <math display="inline"><mrow><msub><mi>k</mi><mi>p</mi></msub></mrow></math>, \
<code>$x$</code></p>'
    >>> math_to_html('<h3 id="term-$C_L$">term $C_L$</h3>')
    '<h3 id="term-$C_L$">term <math display="inline"><mrow><msub><mi>C</mi><mi>L</mi></msub>\
</mrow></math></h3>'
    """
    def replace(m: re.Match) -> str:
        if m.group(1):
            return m.group(1)
        if m.group(2) is not None:
            return tex_to_html(html.unescape(m.group(2).strip()), display=True)
        return tex_to_html(html.unescape(m.group(3)))

    return _CODE_OR_MATH.sub(replace, rendered)
