"""The executed notebooks as the reproduction report uses them: what papermill recorded of a
run (:func:`notebook_info`: run time, parameters) and the notebook as a page of its own
(:func:`notebook_exporter`, :func:`export_notebook`): nbconvert's lab template without the
scripts it would load from a CDN (``templates/resetlab_notebook``), figures embedded, the
markdown's formulas as MathML (:func:`resetlab.paper.report_math.math_to_html`).

nbformat and nbconvert are imported when first used: they take seconds to import, and the
report's other modules (and the tests that read them) do not need them. They come with the
paper extra (``pip install 'resetlab[paper]'``); without it, a call says so in one line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .._extras import require
from .report_math import math_to_html
from .report_structure import templates_dir

__all__ = ["notebook_info", "notebook_exporter", "export_notebook"]


def notebook_info(path: Path) -> dict[str, Any]:
    """What papermill recorded of an executed notebook's run.

    Parameters
    ----------
    path : pathlib.Path
        The executed notebook (``build/notebooks/<stem>.ipynb``).

    Returns
    -------
    dict
        ``duration`` (s) and ``start`` of the run, ``quick`` (its ``quick`` parameter),
        ``kernel`` (the kernel's name) and ``parameters`` (but ``out_dir``); None where the
        notebook records none.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If it is not a notebook.
    ImportError
        If nbformat is not installed (the paper extra), in one line saying so.
    """
    nbformat = require("nbformat", "paper", "resetlab.paper.report_notebooks.notebook_info "
                       "reads the executed notebooks with nbformat")
    nb = nbformat.read(path, as_version=4)
    pm = nb.metadata.get("papermill", {})
    params = pm.get("parameters", {})
    return {"duration": pm.get("duration"), "quick": params.get("quick"),
            "start": pm.get("start_time"), "kernel": nb.metadata.get("kernelspec", {})
            .get("name"),
            "parameters": {k: v for k, v in params.items() if k != "out_dir"}}


def notebook_exporter() -> Any:
    """nbconvert's HTML exporter with the report's notebook template.

    One serves every notebook of a report (each new one would compile the templates again).

    Returns
    -------
    nbconvert.HTMLExporter
        The exporter, images embedded, with the filter ``resetlab_math``
        (:func:`~resetlab.paper.report_math.math_to_html`) that the template applies to the
        markdown cells.

    Raises
    ------
    ImportError
        If nbconvert is not installed (the paper extra), in one line saying so.
    """
    nbconvert = require("nbconvert", "paper", "resetlab.paper.report_notebooks."
                        "notebook_exporter writes the notebooks' pages with nbconvert")
    exporter = nbconvert.HTMLExporter(template_name="resetlab_notebook",
                                      extra_template_basedirs=[str(templates_dir())],
                                      embed_images=True)
    exporter.register_filter("resetlab_math", math_to_html)
    return exporter


def export_notebook(exporter: Any, path: Path, target: Path, back: str, title: str) -> None:
    """Write an executed notebook as a page of the report.

    Parameters
    ----------
    exporter : nbconvert.HTMLExporter
        :func:`notebook_exporter`'s.
    path : pathlib.Path
        The executed notebook.
    target : pathlib.Path
        The page to write (``<report>/notebooks/<stem>.html``).
    back : str
        The link back to the report (``../index.html#table-ii``).
    title : str
        What the page's top line says after the link.

    Raises
    ------
    OSError
        If the notebook cannot be read or the page written.
    ValueError
        If a formula of its markdown cannot be converted.
    """
    body, _ = exporter.from_filename(str(path), resources={"resetlab": {"back": back,
                                                                         "title": title}})
    target.write_text(body, encoding="utf-8")
