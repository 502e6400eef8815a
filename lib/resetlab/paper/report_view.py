"""The reproduction report's page view: each compared row of ``expected/`` as the page shows it
(:class:`Cell`: the paper's value as printed, ours, the difference, the tolerance, the verdict,
coloured by kind), the paper's tables as grids of cells with their footnotes (:func:`grid_view`),
a claim's statement and reason (:func:`split_claim`), our figures (:func:`figure_view`) and the
counts by kind the headings and the header show (:func:`counts`, :func:`tallies`).
"""

from __future__ import annotations

import csv
import os
import re
import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .report_structure import Artefact, FigureFile, Grid
from .results import (
    FAILING,
    INPUT,
    KINDS,
    KNOWN,
    PASS,
    REPRODUCED,
    UNCHANGED,
    ComparisonRow,
    Summary,
)

__all__ = ["Cell", "GridView", "printed_values", "merge_texts", "grid_view", "split_claim",
           "stem_of_figure", "figure_view", "counts", "tallies"]

_KIND_CLASS = {REPRODUCED: "reproduced", INPUT: "input", KNOWN: "known"}
_VERDICT_WORDS = {PASS: "pass", UNCHANGED: "unchanged", "FAIL": "FAIL", "MOVED": "MOVED",
                  "RECOVERED": "RECOVERED", "missing": "missing"}


def printed_values(path: Path) -> dict[tuple[str, int, str], str]:
    """The paper's values exactly as an expected file prints them (``0.0010``).

    Parameters
    ----------
    path : pathlib.Path
        ``expected/<stem>.csv``.

    Returns
    -------
    dict
        ``{(artefact, case, quantity): value as printed}``.

    Raises
    ------
    OSError
        If the file cannot be read.
    KeyError
        If it lacks one of the columns ``artefact``, ``case``, ``quantity`` and ``value``.
    ValueError
        If a case is not an integer.
    """
    with path.open(newline="") as fh:
        return {(r["artefact"].strip(), int(r["case"]), r["quantity"].strip()): r["value"].strip()
                for r in csv.DictReader(fh)}


# -- numbers as the cells print them -------------------------------------------------------------

def _decimals(printed: str) -> int:
    return len(printed.split(".", 1)[1]) if "." in printed else 0


def _fixed(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    return "0" if float(text) == 0 else text


def _signed(value: float, decimals: int) -> str:
    text = _fixed(value, decimals)
    return text if text == "0" or text.startswith("-") else "+" + text


def _significant(value: float) -> str:
    """Three significant digits (``0`` for zero): ``1e-09``, ``-5.68e-14``, ``0.25``."""
    return "0" if value == 0 else f"{value:.3g}"


# -- the view of one compared row ---------------------------------------------------------------

@dataclass
class Cell:
    """One expected row as the page shows it (strings ready for the template).

    Attributes
    ----------
    stem : str
        The notebook whose row it is.
    row : ComparisonRow
        The row compared.
    printed : str
        The paper's value as the expected file prints it (its decimals set ours).
    anchor : str
        The cell's id in the page.
    marker, marker_anchor : str
        The footnote's marker (``D1``, ``n1``) and id, if the cell has one.
    statement, why : str
        A claim's statement and, for a known deviation, its reason (:func:`split_claim`).
    root : str
        The checkout's path, left out of the messages (they name expected/ files).
    sig : bool
        Numbers in significant digits (targets of 0 with tiny tolerances).
    """

    stem: str
    row: ComparisonRow
    printed: str
    anchor: str = ""
    marker: str = ""
    marker_anchor: str = ""
    statement: str = ""
    why: str = ""
    root: str = ""
    sig: bool = False

    @property
    def expected(self):
        """The expected row compared."""
        return self.row.expected

    @property
    def key(self) -> str:
        """``stem|artefact|case|quantity``, the cell's ``data-comparison``."""
        e = self.expected
        return f"{self.stem}|{e.artefact}|{e.case}|{e.quantity}"

    @property
    def kind(self) -> str:
        """The row's kind (reproduced, input, known deviation)."""
        return self.expected.kind

    @property
    def kind_class(self) -> str:
        """The kind as a CSS class's suffix (``reproduced``, ``input``, ``known``)."""
        return _KIND_CLASS[self.kind]

    @property
    def verdict(self) -> str:
        """The comparison's verdict."""
        return self.row.verdict

    @property
    def failed(self) -> bool:
        """Whether the comparison fails."""
        return self.row.failed

    @property
    def css(self) -> str:
        """The cell's CSS classes."""
        return f"kind-{self.kind_class}" + (" failed" if self.failed else "")

    @property
    def verdict_words(self) -> str:
        """The verdict as the cell says it."""
        return _VERDICT_WORDS.get(self.verdict, self.verdict)

    @property
    def verdict_long(self) -> str:
        """The verdict with the kind for a known deviation (``known deviation, unchanged``)."""
        return f"known deviation, {self.verdict_words}" if self.kind == KNOWN else \
            self.verdict_words

    @property
    def _places(self) -> int:
        return _decimals(self.printed) + 1

    def _show(self, value: float | None) -> str:
        if value is None:
            return "–"
        if self.expected.unit == "verdict":
            return "holds" if value else "does not hold"
        return _significant(value) if self.sig else _fixed(value, self._places)

    @property
    def paper(self) -> str:
        """The paper's value, as printed."""
        return self._show(self.expected.value) if self.expected.unit == "verdict" else self.printed

    @property
    def ours(self) -> str:
        """Our value, one decimal more than the paper's."""
        return self._show(self.row.reproduced)

    @property
    def difference(self) -> str:
        """Ours less the paper's, signed ('' for a verdict)."""
        d = self.row.difference
        if d is None or self.expected.unit == "verdict":
            return ""
        if self.sig:
            text = _significant(d)
            return text if text == "0" or text.startswith("-") else "+" + text
        return _signed(d, self._places)

    @property
    def tolerance(self) -> str:
        """The tolerance (``±0.5``; '' for a verdict)."""
        if self.expected.unit == "verdict":
            return ""
        tol = self.expected.tolerance
        return "±" + (_significant(tol) if self.sig else _fixed(tol, self._places))

    @property
    def pinned(self) -> str:
        """A known deviation's pinned value and its tolerance, or ''."""
        e = self.expected
        if e.pinned is None:
            return ""
        text = self._show(e.pinned)
        if e.pinned_tolerance:
            text += " ±" + _fixed(e.pinned_tolerance, self._places)
        return text

    @property
    def unit(self) -> str:
        """The unit as the page writes it ('' for none)."""
        u = self.expected.unit
        return "" if u in ("1", "verdict") else u.replace("um", "µm")

    @property
    def note(self) -> str:
        """The comparison's note."""
        return self.row.note

    @property
    def reason(self) -> str:
        """A known deviation's reason (its source without ``known deviation:``)."""
        src = self.expected.source
        return src.removeprefix(KNOWN + ":").strip() if self.kind == KNOWN else ""

    @property
    def label(self) -> str:
        """``artefact, case N, quantity``."""
        e = self.expected
        return f"{e.artefact}, case {e.case}, {e.quantity}" if e.case else \
            f"{e.artefact}, {e.quantity}"

    @property
    def message(self) -> str:
        """The comparison's one-line message, paths relative to the checkout."""
        text = self.row.message()
        return text.replace(self.root.rstrip(os.sep) + os.sep, "") if self.root else text

    @property
    def title(self) -> str:
        """A one-line summary for the cell's tooltip."""
        return f"{self.label} ({self.stem}): {self.message}"


# -- the paper's tables -------------------------------------------------------------------------

@dataclass
class GridView:
    """A grid as the page shows it: its header, its rows of cells and its footnotes.

    Attributes
    ----------
    grid : Grid
        The grid.
    artefact : Artefact
        Its table.
    header : list of str
        The columns' labels.
    body : list of (str, list) pairs
        Each row's label and cells (None where expected/ has no row for the cell).
    notes : list of dict
        The footnotes: ``kind`` (``deviation`` or ``note``), ``marker``, ``anchor``, ``text``,
        ``cells`` and ``where`` (the cells' row and column labels).
    """

    grid: Grid
    artefact: Artefact
    header: list[str]
    body: list[tuple[str, list[Cell | None]]]
    notes: list[dict[str, Any]] = field(default_factory=list)


_NUMBER = re.compile(r"(\d+(?:\.\d+)?)")


def merge_texts(texts: Sequence[str]) -> str:
    """One text for texts that differ only in their numbers.

    Parameters
    ----------
    texts : sequence of str
        The texts (at least one), alike but for their numbers.

    Returns
    -------
    str
        The first text with each varying number replaced by the texts' values joined by
        ``/``, in their order.

    Examples
    --------
    >>> merge_texts(["kept PM 60.3 deg, GM 6.3 dB", "kept PM 61.6 deg, GM 6.3 dB"])
    'kept PM 60.3/61.6 deg, GM 6.3 dB'
    """
    unique = list(dict.fromkeys(texts))
    if len(unique) == 1:
        return unique[0]
    parts = [_NUMBER.split(t) for t in texts]
    merged = []
    for i, piece in enumerate(parts[0]):
        values = [p[i] for p in parts]
        merged.append(piece if len(set(values)) == 1 else "/".join(values))
    return "".join(merged)


def grid_view(artefact: Artefact, grid: Grid, cells: dict[tuple[str, int, str], Cell],
              used: set[str], index: int) -> GridView:
    """A grid's cells and footnotes.

    The footnotes are the known deviations grouped by reason (reasons that differ only in
    their numbers are one footnote, :func:`merge_texts`) and the rows whose source says more
    than the table's usual source (the calibration cells of Table VII); each cell of a
    footnote gets its marker (``D1``, ``n1``) and the footnote's anchor.

    Parameters
    ----------
    artefact : Artefact
        The table the grid belongs to.
    grid : Grid
        The grid.
    cells : dict
        ``{(stem, case, quantity): cell}`` of the artefact's rows.
    used : set of str
        The keys of the cells already shown; the grid's are added.
    index : int
        The grid's index in the artefact (its footnotes' anchors hold it).

    Returns
    -------
    GridView
        The grid's header, rows and footnotes.
    """
    body: list[tuple[str, list[Cell | None]]] = []
    where: dict[str, tuple[str, str]] = {}  # cell key -> (row label, column label)
    for row_key, row_label in grid.rows:
        line: list[Cell | None] = []
        for col_key, col_label in grid.cols:
            case, quantity = grid.key(row_key, col_key)
            cell = next((cells[(s, case, quantity)] for s in grid.stems
                         if (s, case, quantity) in cells), None)
            if cell is not None:
                used.add(cell.key)
                where[cell.key] = (row_label, col_label)
            line.append(cell)
        body.append((row_label, line))
    view = GridView(grid, artefact, [label for _, label in grid.cols], body)
    present = [c for _, line in body for c in line if c is not None]
    plain = [c.expected.source for c in present if c.kind != KNOWN]
    usual = min(plain, key=lambda s: (-plain.count(s), plain.index(s))) if plain else ""
    groups: dict[tuple[str, str], list[Cell]] = {}
    for c in present:
        if c.kind == KNOWN:
            groups.setdefault(("deviation", _NUMBER.sub("#", c.reason)), []).append(c)
        elif c.expected.source != usual:
            groups.setdefault(("note", c.expected.source), []).append(c)
    prefix = f"{artefact.anchor}-{index}"
    n_dev = n_note = 0
    for (what, _), members in groups.items():
        if what == "deviation":
            n_dev += 1
            marker = f"D{n_dev}"
            text = merge_texts([c.reason for c in members])
        else:
            n_note += 1
            marker = f"n{n_note}"
            text = members[0].expected.source
        anchor = f"{prefix}-{marker.lower()}"
        for c in members:
            c.marker, c.marker_anchor = marker, anchor
        rows: dict[str, list[tuple[str, Cell]]] = {}
        for c in members:
            row_label, col_label = where[c.key]
            rows.setdefault(row_label, []).append((col_label, c))
        view.notes.append({"kind": what, "marker": marker, "anchor": anchor, "text": text,
                           "cells": members, "where": list(rows.items())})
    return view


def _split_top_level(text: str, sep: str) -> tuple[str, str]:
    """``text`` split at the first ``sep`` outside parentheses (``(text, "")`` if none)."""
    depth = 0
    for i, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0 and text.startswith(sep, i):
            return text[:i], text[i + len(sep):]
    return text, ""


def split_claim(source: str) -> tuple[str, str]:
    """A claim's statement and, for a known deviation, its reason.

    Parameters
    ----------
    source : str
        The claim's ``source`` column.

    Returns
    -------
    tuple of (str, str)
        The statement (the source without its leading ``Sec. X (...):`` location) and, for a
        known deviation, the reason that follows it after the first ``;`` outside
        parentheses ('' otherwise).

    Examples
    --------
    >>> split_claim("Sec. IV-A: gain fluctuations; a larger lead")
    ('gain fluctuations; a larger lead', '')
    >>> split_claim("known deviation: Sec. IV-B: the peak (bound; 6 dB); tuned on the bounds")
    ('the peak (bound; 6 dB)', 'tuned on the bounds')
    """
    known = source.startswith(KNOWN + ":")
    text = source.removeprefix(KNOWN + ":").strip()
    head, sep, rest = text.partition(": ")
    statement = rest if sep and len(head) < 60 else text
    if not known:
        return statement, ""
    claim, reason = _split_top_level(statement, "; ")
    return claim, reason


# -- figures and counts ---------------------------------------------------------------------------

def _png_size(path: Path) -> tuple[int, int]:
    """Width and height of a PNG (from its IHDR chunk)."""
    with path.open("rb") as fh:
        head = fh.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise ValueError(f"{path}: not a PNG file")
    return struct.unpack(">II", head[16:24])


def stem_of_figure(name: str, stems: Sequence[str]) -> str | None:
    """The notebook that writes the figure ``<stem>_<what>.png``.

    Parameters
    ----------
    name : str
        The figure's name, without its extension.
    stems : sequence of str
        The notebooks to choose from.

    Returns
    -------
    str or None
        The longest stem that ``name`` starts with (followed by ``_``), or None.

    Examples
    --------
    >>> stem_of_figure("open_loop_fig4", ["open_loop", "closed_loop"])
    'open_loop'
    >>> stem_of_figure("plant_fig1b", ["open_loop"]) is None
    True
    """
    found = [s for s in stems if name.startswith(s + "_")]
    return max(found, key=len) if found else None


def figure_view(f: FigureFile, build: Path, stems: Sequence[str]) -> dict[str, Any]:
    """One of our figures as the page shows it.

    Parameters
    ----------
    f : FigureFile
        The figure.
    build : pathlib.Path
        The build folder holding ``figures/<name>.png`` (and, if any, ``.pdf``).
    stems : sequence of str
        The notebooks, to name the figure's (:func:`stem_of_figure`).

    Returns
    -------
    dict
        ``file`` (``f``), ``png`` and ``pdf`` (paths in the report; ``pdf`` None if there is
        none), ``width`` and ``height`` (the PNG's pixels) and ``stem``.

    Raises
    ------
    OSError
        If the PNG cannot be read.
    ValueError
        If it is not a PNG.
    """
    width, height = _png_size(build / "figures" / f"{f.name}.png")
    pdf = build / "figures" / f"{f.name}.pdf"
    return {"file": f, "png": f"figures/{f.name}.png",
            "pdf": f"figures/{f.name}.pdf" if pdf.is_file() else None,
            "width": width, "height": height, "stem": stem_of_figure(f.name, stems)}


def counts(cells: Iterable[Cell]) -> dict[str, int]:
    """How many cells pass by kind, and how many fail.

    Parameters
    ----------
    cells : iterable of Cell
        The cells.

    Returns
    -------
    dict
        ``{"reproduced": n, "input": n, "known": n, "failed": n}``; a failing cell counts
        under ``failed`` only.
    """
    out = {"reproduced": 0, "input": 0, "known": 0, "failed": 0}
    for c in cells:
        out["failed" if c.failed else c.kind_class] += 1
    return out


def tallies(summary: Summary) -> list[dict[str, Any]]:
    """The header's tiles: per kind, how much of the paper reproduces.

    Parameters
    ----------
    summary : Summary
        The comparison's summary over the paper's stems.

    Returns
    -------
    list of dict
        One per kind, in :data:`~resetlab.paper.results.KINDS`' order: ``kind``, ``css``,
        ``noun`` and ``done`` (the tile's words), ``passed``, ``total`` and ``failed`` (the
        failing verdicts and their numbers).
    """
    words = {REPRODUCED: ("published results", "reproduced within tolerance"),
             INPUT: ("design inputs", "transcribed"),
             KNOWN: ("known deviations", "unchanged")}
    out = []
    for kind in KINDS:
        noun, done = words[kind]
        bad = [(v, n) for k, v, n in summary.counts if k == kind and v in FAILING]
        out.append({"kind": kind, "css": _KIND_CLASS[kind], "noun": noun, "done": done,
                    "passed": summary.passed(kind), "total": summary.total(kind),
                    "failed": bad})
    return out
