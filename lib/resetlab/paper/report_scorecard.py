"""The reproduction report's section beyond the paper, the controller benchmark: the
``scorecard`` notebook's cards (``results/scorecard_cards.csv``: Cases 1-7 and the controller
scored, :func:`read_cards`) as one table per group of measures (:func:`score_tables`: a row per
controller, a column per measure, the unit in its name), the calibration every card shares in
words (:func:`score_common`), and the whole section with its figure and the notebook's own
targets (:func:`beyond_view`).

A value is printed as :mod:`resetlab.paper.scorecard`'s text table prints it (Hz and deg with
one decimal, dB with two, µm with four, others with three or four significant digits); that
module is not imported: it takes seconds (numba), and the report only reads its outputs.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ._formats import format_card_value
from .report_structure import (
    BEYOND,
    BEYOND_STEMS,
    SCORE_GROUPS,
    SCORECARD,
    ScoreColumn,
    ScoreGroup,
    slug,
)
from .report_view import Cell, counts, figure_view, printed_values
from .results import Summary

__all__ = ["CARDS_HEADER", "read_cards", "score_tables", "score_common", "beyond_view"]

#: The columns of a cards CSV (:func:`resetlab.paper.scorecard.write_scorecards_csv`).
CARDS_HEADER = ("controller", "quantity", "value", "unit", "note")
#: The paper's cases' cards (the others are the controllers scored beside them).
_PAPER_CASES = frozenset(f"Case {k}" for k in range(1, 8))
#: Cards quantities the tables state once instead (the same for every controller).
_SCORE_COMMON = ("triangle_amplitude", "noise_std", "hysteresis_width_ratio")


def read_cards(path: Path) -> dict[str, dict[str, tuple[float, str, str]]]:
    """The cards of a cards CSV, in the file's order.

    Parameters
    ----------
    path : pathlib.Path
        ``results/scorecard_cards.csv`` (:func:`resetlab.paper.scorecard.write_scorecards_csv`).

    Returns
    -------
    dict
        ``{controller: {quantity: (value, unit, note)}}``.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If its header is not :data:`CARDS_HEADER`, a line has the wrong number of fields or a
        value is not a number (naming the line), or it has no rows.
    """
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        if tuple(reader.fieldnames or ()) != CARDS_HEADER:
            raise ValueError(f"{path}: header must be {','.join(CARDS_HEADER)}; got "
                             f"{reader.fieldnames}")
        out: dict[str, dict[str, tuple[float, str, str]]] = {}
        for line, r in enumerate(reader, start=2):
            if None in r or any(v is None for v in r.values()):
                raise ValueError(f"{path}:{line}: wrong number of fields")
            try:
                value = float(r["value"])
            except ValueError:
                raise ValueError(f"{path}:{line}: value is not a number: {r['value']!r}") \
                    from None
            out.setdefault(r["controller"], {})[r["quantity"]] = (value, r["unit"], r["note"])
    if not out:
        raise ValueError(f"{path}: no rows")
    return out


def _show(value: float, unit: str) -> str:
    """A card's value as the table prints it ('–' for nan; minus signs, not hyphens)."""
    if math.isnan(value):
        return "–"
    return format_card_value(value, unit).replace("-", "−")


def _unit_label(unit: str) -> str:
    return "" if unit == "1" else f" ({unit.replace('um', 'µm')})"


def _score_cell(cards: Mapping, name: str, col: ScoreColumn) -> dict[str, str]:
    """One cell of the scorecard's tables: its text and the card's note (the tooltip)."""
    got = [cards[name].get(q) for q in col.quantities]
    if any(g is None for g in got):
        return {"text": "–", "note": ""}
    if len(got) == 2:  # a band (from, to); nan: none
        lo, hi = got[0][0], got[1][0]
        text = "none" if math.isnan(lo) or math.isnan(hi) else f"{lo:.0f}-{hi:.0f}"
        return {"text": text, "note": ""}
    value, unit, note = got[0]
    return {"text": _show(value, unit), "note": note}


def score_tables(cards: Mapping[str, Mapping[str, tuple[float, str, str]]]
                 ) -> list[dict[str, Any]]:
    """The cards as one table per group of :data:`~resetlab.paper.report_structure.SCORE_GROUPS`.

    A group's column whose quantities no card has is left out, and a group left without
    columns; the quantities of the cards in no group (but those every card shares, said once
    by :func:`score_common`) make a last table, "Other measures".

    Parameters
    ----------
    cards : mapping
        :func:`read_cards`' ``{controller: {quantity: (value, unit, note)}}``; the
        controllers that are not the paper's Cases 1-7 are those scored (their rows are
        marked).

    Returns
    -------
    list of dict
        One per table: ``title``, ``what``, ``header`` (the columns' labels with their units),
        ``rows`` (``name``, ``controller``: whether it is one scored, and ``cells``: each its
        ``text`` and ``note``) and ``anchor``.
    """
    names = list(cards)
    units: dict[str, str] = {}
    for card in cards.values():
        for q, (_, unit, _) in card.items():
            units.setdefault(q, unit)
    groups = [ScoreGroup(g.title, g.what,
                         tuple(c for c in g.columns if all(q in units for q in c.quantities)))
              for g in SCORE_GROUPS]
    listed = {q for g in SCORE_GROUPS for c in g.columns for q in c.quantities}
    rest = tuple(ScoreColumn((q,), q) for q in units
                 if q not in listed and q not in _SCORE_COMMON)
    if rest:
        groups.append(ScoreGroup("Other measures", "", rest))
    tables = []
    for g in groups:
        if not g.columns:
            continue
        header = [c.label + _unit_label(units[c.quantities[0]]) for c in g.columns]
        rows = [{"name": n, "controller": n not in _PAPER_CASES,
                 "cells": [_score_cell(cards, n, c) for c in g.columns]}
                for n in names]
        tables.append({"title": g.title, "what": g.what, "header": header, "rows": rows,
                       "anchor": "score-" + slug(g.title)})
    return tables


def score_common(cards: Mapping[str, Mapping[str, tuple[float, str, str]]]) -> str:
    """The calibration every card shares, in words.

    Parameters
    ----------
    cards : mapping
        :func:`read_cards`' cards; the last one's values are said.

    Returns
    -------
    str
        E.g. ``triangle amplitude 0.1316 µm, sensor noise 0.96 nm``, or '' if the card has
        none of them.

    Examples
    --------
    >>> score_common({"Case 1": {"triangle_amplitude": (0.13164, "um", ""),
    ...                          "noise_std": (0.00096, "um", "")}})
    'triangle amplitude 0.1316 µm, sensor noise 0.96 nm'
    """
    last = cards[list(cards)[-1]]
    parts = []
    if "triangle_amplitude" in last:
        parts.append(f"triangle amplitude {last['triangle_amplitude'][0]:.4f} µm")
    if "noise_std" in last:
        parts.append(f"sensor noise {1e3 * last['noise_std'][0]:.2f} nm")
    if "hysteresis_width_ratio" in last:
        parts.append(f"actuator hysteresis {100 * last['hysteresis_width_ratio'][0]:.2f} % wide")
    return ", ".join(parts)


def _beyond_spec(info: Mapping[str, Any]) -> str:
    """Which controller file the scorecard notebook scored, in words."""
    given = (info.get("parameters") or {}).get("spec_path") or ""
    return (f"spec_path {given}" if given else
            "the default spec, results/design_case8.json of the design notebook")


def beyond_view(build: Path, expected: Path, beyond: Mapping[str, Any], root: str
                ) -> dict[str, Any]:
    """The section beyond the paper as the page shows it.

    Parameters
    ----------
    build : pathlib.Path
        The build folder (its ``figures/`` hold the scorecard's figure).
    expected : pathlib.Path
        The folder of the expected files (``scorecard.csv``: the notebook's targets).
    beyond : mapping
        ``{"comparisons": {stem: rows}, "notebooks": {stem: info}, "cards": cards}`` of
        :data:`~resetlab.paper.report_structure.BEYOND_STEMS` (the scorecard's included).
    root : str
        The checkout's path, left out of the cells' messages.

    Returns
    -------
    dict
        ``anchor``, ``title``, ``controller`` (the scored one's name), ``others`` (the
        controllers scored after it: Case 9 by default), ``spec`` and ``quick``
        (what the notebook scored, and whether in a quick run), ``tables``
        (:func:`score_tables`, each with ``after``: :func:`score_common` under Table VII),
        ``figure`` and ``figure_art`` (its anchor and label), ``front`` and ``front_art``
        (the design notebook's front, likewise), ``rest`` (the targets by
        artefact: ``caption`` and ``cells``), ``counts``, ``summary``, ``failures`` and
        ``notebooks`` (the stems rendered).

    Raises
    ------
    OSError
        If ``scorecard.csv`` or a figure cannot be read.
    KeyError
        If a row's key is not in ``scorecard.csv``.
    ValueError
        If the figure is not a PNG.
    """
    printed = printed_values(expected / f"{SCORECARD}.csv")
    cells = []
    for row in beyond["comparisons"][SCORECARD]:
        e = row.expected
        cell = Cell(SCORECARD, row, printed[e.key], root=root, sig=True)
        cell.anchor = "row-" + slug(f"{SCORECARD} {e.artefact} {e.case} {e.quantity}")
        cells.append(cell)
    rest: dict[str, list[Cell]] = {}
    for c in sorted(cells, key=lambda c: c.expected.unit == "verdict"):  # values, then verdicts
        rest.setdefault(c.expected.artefact, []).append(c)
    cards = beyond["cards"]
    info = beyond["notebooks"][SCORECARD]
    tables = score_tables(cards)
    for t in tables:  # the calibration every card shares, said once under Table VII
        t["after"] = score_common(cards) if t["title"].startswith("Table VII") else ""
    return {"anchor": BEYOND.anchor, "title": BEYOND.title, "controller": list(cards)[7],
            "others": list(cards)[8:],
            "spec": _beyond_spec(info), "quick": bool(info.get("quick")),
            "tables": tables,
            "figure": figure_view(BEYOND.figure, build, [SCORECARD]),
            "figure_art": {"anchor": BEYOND.figure_anchor, "label": BEYOND.figure_label},
            "front": figure_view(BEYOND.front, build, list(BEYOND_STEMS)),
            "front_art": {"anchor": BEYOND.front_anchor, "label": BEYOND.front_label},
            "rest": [{"caption": BEYOND.captions.get(a, a), "cells": cs}
                     for a, cs in rest.items()],
            "counts": counts(cells), "summary": Summary.of(beyond["comparisons"][SCORECARD]),
            "failures": [c for c in cells if c.failed],
            "notebooks": list(BEYOND_STEMS)}
