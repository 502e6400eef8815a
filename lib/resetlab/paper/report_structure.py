"""The paper's structure as the reproduction report shows it: its sections, its tables and
figures in the order it prints them (each with its caption and what reproduces it: grids of
comparison cells, or our figures) and the section beyond the paper, the controller benchmark
(the scorecard's groups of measures, its figure and captions).

The text is data: ``templates/paper.toml``, beside the report's templates (its comments say
what each key holds). :func:`load_structure` reads such a file into the dataclasses here; the
package's file is read once, on import, into :data:`STRUCTURE` and the names the report uses
(:data:`SECTIONS`, :data:`ARTEFACTS`, :data:`SCORE_GROUPS`, :data:`BEYOND`, ...). The texts are
trusted HTML (``φ<sub>l</sub>``), put into the page as they are; a text's line breaks and runs
of spaces are one space each.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from .results import KNOWN

__all__ = [
    "NOTEBOOK_ORDER", "BEYOND_STEMS", "SCORECARD", "SCORECARD_CARDS", "STRUCTURE_FILE",
    "Section", "FigureFile", "Grid", "Artefact", "ScoreColumn", "ScoreGroup", "Beyond",
    "Structure", "templates_dir", "slug", "load_structure", "section_of", "STRUCTURE",
    "SECTIONS", "ARTEFACTS", "SCORE_GROUPS", "BEYOND", "BEYOND_ANCHOR", "BEYOND_TITLE",
    "BEYOND_CAPTIONS",
]

#: The notebooks in the order the report lists them (the order of the paper's artefacts).
NOTEBOOK_ORDER = ("plant", "cglp_hosidf", "shaping_filter", "open_loop", "closed_loop",
                  "sensitivity", "multiple_reset", "tracking", "virtual_experiment")

#: The notebooks beyond the paper that the report shows (its last section, the controller
#: benchmark) and renders: ``scorecard``, and ``design``, whose Case 8 and results the
#: scorecard's default targets read. (``toolbox_example``, which nothing here shows, is left out.)
BEYOND_STEMS = ("scorecard", "design")
SCORECARD = "scorecard"
#: The scorecard notebook's cards (``results/<name>.csv``) and figure (``figures/<name>.png``).
SCORECARD_CARDS = "scorecard_cards"

#: The structure's data file in :func:`templates_dir`.
STRUCTURE_FILE = "paper.toml"


def templates_dir() -> Path:
    """The folder holding the report's templates, its CSS and the paper's structure.

    The page's template ``report.html.j2`` and ``report.css``, the notebook template
    ``resetlab_notebook/`` and :data:`STRUCTURE_FILE`.

    Returns
    -------
    pathlib.Path
        The package's ``resetlab/paper/templates`` folder.
    """
    return Path(str(resources.files("resetlab.paper") / "templates"))


def slug(text: str) -> str:
    """``text`` as an HTML id: lower case, each run of other characters than ``a-z0-9`` a ``-``.

    Parameters
    ----------
    text : str
        Any text (a label, a row's key).

    Returns
    -------
    str
        The slug, without a leading or trailing ``-``.

    Examples
    --------
    >>> slug("Table VII")
    'table-vii'
    >>> slug("open_loop Table III 1 pm")
    'open-loop-table-iii-1-pm'
    """
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


# -- the dataclasses --------------------------------------------------------------------------

@dataclass(frozen=True)
class Section:
    """A section of the paper, as the ``source`` column of ``expected/`` names it.

    Attributes
    ----------
    key : str
        ``IV-A`` (of ``Sec. IV-A``), or ``project`` and ``other`` for the report's own.
    title : str
        The paper's title of the section.
    note : str
        What the page says under the title ('' for nothing).
    heading : str
        What the page calls it (``Sec. <key>`` unless given).
    """

    key: str
    title: str
    note: str = ""
    heading: str = ""

    def __post_init__(self) -> None:
        if not self.heading:
            object.__setattr__(self, "heading", f"Sec. {self.key}")

    @property
    def anchor(self) -> str:
        """The section's id in the page (``sec-iv-a``)."""
        return "sec-" + slug(self.key)


@dataclass(frozen=True)
class FigureFile:
    """One of our figures: ``build/figures/<name>.png`` (and ``.pdf``), what it shows.

    Attributes
    ----------
    name : str
        The file's name without its extension.
    shows : str
        What it shows (trusted HTML).
    title : str
        Its title when its artefact has several figures ('' for none).
    """

    name: str
    shows: str
    title: str = ""


@dataclass(frozen=True)
class Grid:
    """One table of comparison cells laid out as the paper prints it.

    Attributes
    ----------
    stems : tuple of str
        The notebooks whose rows of the artefact fill the cells (the first that has a cell's).
    rows, cols : tuple of (key, label) pairs
        The rows and columns: a key on the ``quantity`` axis is a quantity, on the ``case``
        axis a case number; the labels are trusted HTML.
    row_axis : {"quantity", "case"}
        What the rows are (the columns are the other).
    title : str
        The table's caption ('' for none).
    """

    stems: tuple[str, ...]
    rows: tuple[tuple[Any, str], ...]
    cols: tuple[tuple[Any, str], ...]
    row_axis: str = "quantity"
    title: str = ""

    def key(self, row: Any, col: Any) -> tuple[int, str]:
        """``(case, quantity)`` of a cell.

        Parameters
        ----------
        row, col : int or str
            The keys of the cell's row and column.

        Returns
        -------
        tuple of (int, str)
            The case number and the quantity.
        """
        return (int(col), str(row)) if self.row_axis == "quantity" else (int(row), str(col))


@dataclass(frozen=True)
class Artefact:
    """A table or figure of the paper: its label, section, caption and what reproduces it.

    Attributes
    ----------
    label : str
        ``Table II``, ``Fig. 3``.
    section : str
        The key of its :class:`Section`.
    caption : str
        The paper's caption, in words (trusted HTML).
    title : str
        What it is, in a few words, after the label in its heading.
    grids : tuple of Grid
        The tables of comparison cells that reproduce it.
    figures : tuple of FigureFile
        Our figures that reproduce it.
    caption_note : str
        Our remark on the paper's caption ('' for none).
    """

    label: str
    section: str
    caption: str
    title: str = ""
    grids: tuple[Grid, ...] = ()
    figures: tuple[FigureFile, ...] = ()
    caption_note: str = ""

    @property
    def kind(self) -> str:
        """``table`` or ``figure``."""
        return "table" if self.label.startswith("Table") else "figure"

    @property
    def anchor(self) -> str:
        """The artefact's id in the page (``table-ii``)."""
        return slug(self.label)


@dataclass(frozen=True)
class ScoreColumn:
    """A column of the scorecard's tables: a quantity of the cards, or a band of two.

    Attributes
    ----------
    quantities : tuple of str
        The quantity, or two (``from``, ``to``) shown as a band.
    label : str
        The column's name before its unit (trusted HTML).
    """

    quantities: tuple[str, ...]
    label: str


@dataclass(frozen=True)
class ScoreGroup:
    """One of the scorecard's tables: its title, what the group of measures is, its columns.

    Attributes
    ----------
    title : str
        The table's title.
    what : str
        What the group of measures is (trusted HTML).
    columns : tuple of ScoreColumn
        Its columns, in order.
    """

    title: str
    what: str
    columns: tuple[ScoreColumn, ...]


@dataclass(frozen=True)
class Beyond:
    """The section beyond the paper (the controller benchmark) and its texts.

    Attributes
    ----------
    anchor, title : str
        The section's id and heading.
    figure : FigureFile
        The scorecard's figure.
    figure_anchor, figure_label : str
        The id prefix and the label its ``<figure>`` takes.
    front : FigureFile
        The multi-objective design's front (the design notebook's figure).
    front_anchor, front_label : str
        Its id prefix and label.
    captions : mapping of str to str
        The captions of the scorecard's target rows that no grid holds, by artefact.
    """

    anchor: str
    title: str
    figure: FigureFile
    figure_anchor: str
    figure_label: str
    front: FigureFile
    front_anchor: str
    front_label: str
    captions: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Structure:
    """A structure file's content.

    Attributes
    ----------
    sections : tuple of Section
        The paper's sections.
    artefacts : tuple of Artefact
        Its tables and figures, in the order it prints them.
    score_groups : tuple of ScoreGroup
        The scorecard's groups of measures.
    beyond : Beyond
        The section beyond the paper.
    """

    sections: tuple[Section, ...]
    artefacts: tuple[Artefact, ...]
    score_groups: tuple[ScoreGroup, ...]
    beyond: Beyond


# -- the loader ---------------------------------------------------------------------------------

_SPACES = re.compile(r"[ \t\r\n]+")


def _text(table: Mapping[str, Any], key: str, default: str | None = None) -> str:
    """A text of ``table``, each run of ASCII whitespace one space (non-breaking spaces stay)."""
    value = table.get(key, default)
    if value is None:
        raise ValueError(f"no {key!r} in {dict(table)!r:.80}")
    if not isinstance(value, str):
        raise ValueError(f"{key!r} must be a string, not {value!r}")
    return _SPACES.sub(" ", value).strip()


def _axis(keys: list[Any], labels: Mapping[str, str], where: str) -> tuple[tuple[Any, str], ...]:
    """A grid's rows or columns: case numbers (labelled ``Case N``) or quantities (labelled by
    ``labels``)."""
    out = []
    for k in keys:
        if isinstance(k, int):
            out.append((k, f"Case {k}"))
        elif isinstance(k, str) and k in labels:
            out.append((k, labels[k]))
        else:
            raise ValueError(f"{where}: {k!r} is neither a case number nor a quantity of "
                             f"[labels]")
    return tuple(out)


def _grid(table: Mapping[str, Any], labels: Mapping[str, str], where: str) -> Grid:
    rows, cols = (_axis(table[k], labels, where) for k in ("rows", "cols"))
    kinds = {isinstance(k, int) for k, _ in rows}, {isinstance(k, int) for k, _ in cols}
    if kinds not in (({False}, {True}), ({True}, {False})):
        raise ValueError(f"{where}: one of rows and cols must be quantities, the other cases")
    return Grid(tuple(table["stems"]), rows, cols,
                row_axis="case" if kinds[0] == {True} else "quantity",
                title=_text(table, "title", ""))


def _figure(table: Mapping[str, Any]) -> FigureFile:
    return FigureFile(_text(table, "name"), _text(table, "shows"), _text(table, "title", ""))


def _column(pair: list[Any]) -> ScoreColumn:
    quantities, label = pair
    quantities = (quantities,) if isinstance(quantities, str) else tuple(quantities)
    return ScoreColumn(quantities, _SPACES.sub(" ", label).strip())


def _structure(data: Mapping[str, Any]) -> Structure:
    labels = {k: _SPACES.sub(" ", v).strip() for k, v in data["labels"].items()}
    sections = tuple(Section(_text(s, "key"), _text(s, "title"), _text(s, "note", ""),
                             _text(s, "heading", "")) for s in data["section"])
    keys = {s.key for s in sections}
    artefacts = []
    for a in data["artefact"]:
        label = _text(a, "label")
        if a.get("section") not in keys:
            raise ValueError(f"{label}: section {a.get('section')!r} is not a [[section]]")
        artefacts.append(Artefact(
            label, a["section"], _text(a, "caption"), title=_text(a, "title", ""),
            grids=tuple(_grid(g, labels, label) for g in a.get("grid", ())),
            figures=tuple(_figure(f) for f in a.get("figure", ())),
            caption_note=_text(a, "caption_note", "")))
    groups = tuple(ScoreGroup(_text(g, "title"), _text(g, "what", ""),
                              tuple(_column(c) for c in g["columns"]))
                   for g in data["score_group"])
    b = data["beyond"]
    beyond = Beyond(_text(b, "anchor"), _text(b, "title"), _figure(b["figure"]),
                    _text(b, "figure_anchor"), _text(b, "figure_label"), _figure(b["front"]),
                    _text(b, "front_anchor"), _text(b, "front_label"),
                    {k: _text(b["captions"], k) for k in b.get("captions", {})})
    return Structure(sections, tuple(artefacts), groups, beyond)


def load_structure(path: Path | str | None = None) -> Structure:
    """The paper's structure from a TOML file like the package's ``templates/paper.toml``.

    Parameters
    ----------
    path : pathlib.Path or str, optional
        The file (default: :data:`STRUCTURE_FILE` in :func:`templates_dir`).

    Returns
    -------
    Structure
        The sections, the artefacts in the file's order, the scorecard's groups of measures
        and the section beyond the paper.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If it is not TOML, or misses a key, names an unknown section or a quantity without a
        label, or has a grid whose rows and columns are not one of quantities and one of
        cases (the message names the file).
    """
    path = Path(path) if path is not None else templates_dir() / STRUCTURE_FILE
    try:
        with path.open("rb") as fh:
            return _structure(tomllib.load(fh))
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError) as exc:
        what = f"no key {exc}" if isinstance(exc, KeyError) else str(exc)
        raise ValueError(f"{path}: {what}") from None


#: The package's structure file, read on import.
STRUCTURE = load_structure()
#: The paper's sections, and its tables and figures in the order it prints them (figures
#: reproduced by more than one notebook list each of ours).
SECTIONS, ARTEFACTS = STRUCTURE.sections, STRUCTURE.artefacts
#: The scorecard's measures, one table per group. A quantity of the cards in no group is shown
#: in a last table of its own.
SCORE_GROUPS = STRUCTURE.score_groups
#: The section beyond the paper (the controller benchmark); its anchor, title and the captions
#: of its target rows that no grid holds, by artefact.
BEYOND = STRUCTURE.beyond
BEYOND_ANCHOR, BEYOND_TITLE, BEYOND_CAPTIONS = BEYOND.anchor, BEYOND.title, BEYOND.captions

_SECTION_OF_TABLE = {a.label: a.section for a in ARTEFACTS}
_SECTION_RE = re.compile(r"\bSec\. ([IVX]+(?:-[A-Z])?)")
_TABLE_RE = re.compile(r"\bTable ([IVX]+)\b")


def section_of(source: str) -> str:
    """The key of the section a row's ``source`` names (a section, a table or a figure).

    A source starts with what it names: ``Sec. IV-A: ...``, ``Table VI: ...``.

    Parameters
    ----------
    source : str
        A row's ``source`` column (``known deviation:`` first for a known deviation).

    Returns
    -------
    str
        The section's key; ``project`` for a source starting ``this project``, ``other``
        when it names no section and no table of :data:`ARTEFACTS`.

    Examples
    --------
    >>> section_of("known deviation: Table VI: the crossover grows")
    'V-A'
    >>> section_of("Conclusion: about 55 Hz")
    'other'
    """
    text = source.removeprefix(KNOWN + ":").strip()
    if text.lower().startswith("this project"):
        return "project"
    m = _SECTION_RE.search(text)
    if m:
        return m.group(1)
    m = _TABLE_RE.search(text)
    if m and f"Table {m.group(1)}" in _SECTION_OF_TABLE:
        return _SECTION_OF_TABLE[f"Table {m.group(1)}"]
    return "other"
