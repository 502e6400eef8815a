"""The reproduction report: one HTML page that puts every number and figure of the paper beside
this project's, in the paper's order.

``python -m resetlab.paper.report --build build`` (``make report``) reads ``build/results/``,
``build/notebooks/`` and ``build/figures/`` (what ``make all`` writes) and ``expected/``, and
writes ``build/report/``:

- ``index.html``: a header saying how much reproduces, by kind (published results reproduced
  within tolerance, design inputs transcribed, known deviations unchanged), the git commit, the
  date, the package versions, the machine and each notebook's run time; then one section per
  section of the paper holding its tables and figures in the paper's order (Fig. 1b, Figs. 3-4,
  Tables II-III, ..., Fig. 12, Table VII): each table cell by cell (the paper's value, ours, the
  difference, the tolerance and the verdict, coloured by kind), each figure with the paper's
  caption and what ours shows, the paper's claims with their verdicts and numbers, and every
  known deviation with its reason; then, after the paper's sections, one beyond the paper,
  "Beyond the paper: the controller benchmark": the ``scorecard`` notebook's controller
  beside Cases 1-7 (``results/scorecard_cards.csv``, one table per group of measures, a row
  per controller, the unit in each column's name), its figure (``scorecard_cards``), and its
  own targets (``expected/scorecard.csv``) with their verdicts, coloured by kind as the
  paper's rows are; these are not counted in the header's summary;
- ``figures/``: the figures (PNG, and the PDF beside it), copied;
- ``notebooks/<stem>.html``: each executed notebook rendered by nbconvert (its lab template,
  without the scripts it would load from a CDN: ``templates/resetlab_notebook/``), figures
  embedded, the markdown's formulas as MathML (:func:`math_to_html`, since no MathJax is
  loaded):
  the paper's notebooks and :data:`BEYOND_STEMS` (``scorecard``, and ``design``, whose Case 8
  and results the scorecard's default targets read); ``toolbox_example``, which the report
  does not show, is not rendered.

The pages load nothing from the network (the CSS is embedded, no web fonts, no scripts), so
they work from ``file://``; the report prints on A4 with every table and figure kept whole. It is
rendered from the Jinja2 template ``templates/report.html.j2`` (the engine nbconvert uses) and
is byte-identical from one run to the next apart from the block between ``<!-- volatile -->``
and ``<!-- /volatile -->`` (date, commit, versions, machine, run times).

The CLI exits with status 1 and names every problem when a stem's results, its executed notebook
or a figure is missing (the scorecard's results, cards, executed notebook and figure and the
design notebook's results and executed copy included), or a file cannot be read; it writes
nothing then (the previous report, if any, stays). Rows that fail the comparison do not stop
it: they are shown in red (the comparison, ``python -m resetlab.paper.compare``, is what fails
``make all`` on a mismatch).

This module is the command line and its two steps, :func:`build_report` (check and read the
inputs, write the folder) and :func:`render` (the page); the rest is in modules of their own:
``report_structure`` (the paper's sections, tables and figures with their captions, read from
``templates/paper.toml``), ``report_view`` (the cells, grids, figures and counts the page
shows), ``report_scorecard`` (the section beyond the paper), ``report_math`` (the notebooks'
formulas as MathML), ``report_notebooks`` (the executed notebooks' run facts and pages) and
``report_environment`` (the header's date, commit, versions and machine).
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .report_environment import collect_environment
from .report_math import math_to_html, tex_to_html
from .report_notebooks import export_notebook, notebook_exporter, notebook_info
from .report_scorecard import beyond_view, read_cards
from .report_structure import (
    ARTEFACTS,
    BEYOND,
    BEYOND_ANCHOR,
    BEYOND_STEMS,
    NOTEBOOK_ORDER,
    SCORECARD,
    SCORECARD_CARDS,
    SECTIONS,
    FigureFile,
    section_of,
    slug,
    templates_dir,
)
from .report_view import (
    Cell,
    counts,
    figure_view,
    grid_view,
    printed_values,
    split_claim,
    stem_of_figure,
    tallies,
)
from .results import (
    EXAMPLE_STEMS,
    ComparisonRow,
    Summary,
    build_dir,
    compare_stem,
    expected_dir,
)
from .runner import CommandParser, UsageError, run_command

__all__ = ["NOTEBOOK_ORDER", "ARTEFACTS", "SECTIONS", "BEYOND_STEMS", "ReportError",
           "templates_dir", "collect_environment", "tex_to_html", "math_to_html", "render",
           "build_report", "main"]

VOLATILE_START, VOLATILE_END = "<!-- volatile -->", "<!-- /volatile -->"

class ReportError(RuntimeError):
    """The report cannot be built: ``problems`` lists each missing or unreadable input.

    Parameters
    ----------
    problems : sequence of str
        One line per problem (kept as the tuple ``problems``; the message lists them).
    """

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = tuple(problems)
        super().__init__(f"cannot build the report ({len(self.problems)} problem(s)):\n"
                         + "\n".join(f"  {p}" for p in self.problems))


# -- inputs ---------------------------------------------------------------------------------------

def _stems(expected: Path) -> list[str]:
    found = sorted(p.stem for p in expected.glob("*.csv") if p.stem not in EXAMPLE_STEMS)
    order = {s: i for i, s in enumerate(NOTEBOOK_ORDER)}
    return sorted(found, key=lambda s: (order.get(s, len(order)), s))


def _figure_names() -> list[str]:
    return [f.name for a in ARTEFACTS for f in a.figures]


def _other_figures(build: Path, stems: Sequence[str]) -> list[str]:
    """Figures in ``build/figures/`` of the stems that no artefact shows (shown at the end)."""
    known = set(_figure_names())
    return sorted(p.stem for p in (build / "figures").glob("*.png")
                  if p.stem not in known and stem_of_figure(p.stem, stems))


def _check_inputs(build: Path, expected: Path, stems: Sequence[str]) -> list[str]:
    problems = []
    if not stems:
        problems.append(f"no expected/*.csv in {expected}")
    for stem in stems:
        results = build / "results" / f"{stem}.csv"
        if not results.is_file():
            problems.append(f"{stem}: no results at {results}: run its notebook first "
                            f"(make nb-{stem}, or make all)")
        nb = build / "notebooks" / f"{stem}.ipynb"
        if not nb.is_file():
            problems.append(f"{stem}: no executed notebook at {nb}: run it first "
                            f"(make nb-{stem}, or make all)")
    for name in _figure_names():
        stem = stem_of_figure(name, stems)
        if stem is None:
            continue  # a figure of a notebook that is not in expected/ (none today)
        for ext in ("png", "pdf"):
            path = build / "figures" / f"{name}.{ext}"
            if not path.is_file():
                problems.append(f"{stem}: no figure {path}: run its notebook again "
                                f"(make nb-{stem})")
    return problems


def _check_beyond(build: Path, expected: Path) -> list[str]:
    """What the section beyond the paper needs: the scorecard's targets, results, cards,
    executed notebook and figure, and the design notebook's results, executed copy (rendered
    beside it) and front figure."""
    problems = []
    targets = expected / f"{SCORECARD}.csv"
    if not targets.is_file():
        problems.append(f"{SCORECARD}: no targets at {targets}")
    for rel, what in ((f"results/{SCORECARD}.csv", "no results"),
                      (f"results/{SCORECARD_CARDS}.csv", "no cards"),
                      (f"notebooks/{SCORECARD}.ipynb", "no executed notebook"),
                      (f"figures/{SCORECARD_CARDS}.png", "no figure"),
                      (f"figures/{SCORECARD_CARDS}.pdf", "no figure")):
        if not (build / rel).is_file():
            problems.append(f"{SCORECARD}: {what} at {build / rel}: run its notebook "
                            f"(make nb-{SCORECARD}, or make all)")
    for stem in BEYOND_STEMS:
        if stem == SCORECARD:
            continue
        figures = ((f"figures/{BEYOND.front.name}.png", "no figure"),
                   (f"figures/{BEYOND.front.name}.pdf", "no figure")) \
            if stem_of_figure(BEYOND.front.name, [stem]) == stem else ()
        for rel, what in ((f"results/{stem}.csv", "no results"),
                          (f"notebooks/{stem}.ipynb", "no executed notebook"), *figures):
            if not (build / rel).is_file():
                problems.append(f"{stem}: {what} at {build / rel}: run it first "
                                f"(make nb-{stem}, or make all)")
    return problems


def render(build: Path, expected: Path, environment: Mapping[str, Any],
           notebooks: Mapping[str, dict[str, Any]],
           comparisons: Mapping[str, Sequence[ComparisonRow]],
           beyond: Mapping[str, Any] | None = None) -> str:
    """The page's HTML from the comparisons (no file is read but the template and figure sizes).

    Parameters
    ----------
    build : pathlib.Path
        The build folder (its ``figures/`` are measured and listed).
    expected : pathlib.Path
        The folder of the expected files (the paper's printed values are read from them).
    environment : mapping
        The header's facts, as :func:`collect_environment` gives them.
    notebooks : mapping
        ``{stem: info}`` of the paper's executed notebooks (run time, parameters).
    comparisons : mapping
        ``{stem: compared rows}`` of the paper's stems.
    beyond : mapping, optional
        The section beyond the paper: ``{"comparisons": {stem: rows}, "notebooks": {stem:
        info}}`` of :data:`BEYOND_STEMS` and ``"cards"``, the scorecard's ``{controller:
        {quantity: (value, unit, note)}}``. Its rows are not counted in the header's summary.

    Returns
    -------
    str
        The page.

    Raises
    ------
    KeyError
        If a stem of ``comparisons`` has no entry in ``notebooks`` or a row's key is not in
        its expected file.
    """
    import jinja2

    stems = list(comparisons)
    root = str(expected.resolve().parent)
    cells: dict[tuple[str, str, int, str], Cell] = {}  # (stem, artefact, case, quantity)
    by_stem: dict[str, list[Cell]] = {}
    for stem in stems:
        printed = printed_values(expected / f"{stem}.csv")
        for row in comparisons[stem]:
            e = row.expected
            cell = Cell(stem, row, printed[e.key], root=root)
            cell.anchor = "row-" + slug(f"{stem} {e.artefact} {e.case} {e.quantity}")
            cells[(stem, e.artefact, e.case, e.quantity)] = cell
            by_stem.setdefault(stem, []).append(cell)

    used: set[str] = set()
    sections = []
    for sec in SECTIONS:
        arts = []
        for art in (a for a in ARTEFACTS if a.section == sec.key):
            grids = []
            for i, grid in enumerate(art.grids):
                pool = {(s, c, q): cell for (s, a, c, q), cell in cells.items()
                        if a == art.label and s in grid.stems}
                grids.append(grid_view(art, grid, pool, used, i))
            extra = [c for (s, a, _, _), c in cells.items()
                     if a == art.label and any(s in g.stems for g in art.grids)
                     and c.key not in used]
            used.update(c.key for c in extra)
            figures = [figure_view(f, build, stems) for f in art.figures
                       if stem_of_figure(f.name, stems)]
            members = [c for g in grids for _, line in g.body for c in line if c] + extra
            notebook_stems = sorted({c.stem for c in members} | {f["stem"] for f in figures},
                                    key=stems.index)
            arts.append({"artefact": art, "grids": grids, "extra": extra, "figures": figures,
                         "counts": counts(members), "notebooks": notebook_stems})
        text_rows = [c for (_, a, _, _), c in cells.items()
                     if a == f"Sec. {sec.key}" and c.key not in used]
        used.update(c.key for c in text_rows)
        sections.append({"section": sec, "artefacts": arts, "text_rows": text_rows,
                         "claims": []})
    by_key = {s["section"].key: s for s in sections}
    for stem in stems:
        for c in by_stem[stem]:
            if c.expected.artefact == "claim" and c.key not in used:
                c.statement, c.why = split_claim(c.expected.source)
                by_key[section_of(c.expected.source)]["claims"].append(c)
                used.add(c.key)
    for s in sections:
        s["claim_counts"] = counts(s["claims"])
        s["counts"] = counts([c for a in s["artefacts"] for g in a["grids"]
                              for _, line in g.body for c in line if c]
                             + [c for a in s["artefacts"] for c in a["extra"]]
                             + s["text_rows"] + s["claims"])
    other = [c for stem in stems for c in by_stem[stem] if c.key not in used]
    other_figures = [figure_view(FigureFile(name, ""), build, stems)
                     for name in _other_figures(build, stems)]
    sections = [s for s in sections if s["artefacts"] or s["claims"] or s["text_rows"]]

    summary = sum((Summary.of(comparisons[s]) for s in stems), Summary())
    per_stem = [{"stem": s, "summary": Summary.of(comparisons[s]).line(every_kind=False),
                 "html": f"notebooks/{s}.html", **notebooks[s]} for s in stems]
    total_time = sum(n["duration"] or 0.0 for n in notebooks.values())
    failures = [c for s in stems for c in by_stem[s] if c.failed]
    modes = {n["quick"] for n in notebooks.values()}
    beyond_section, beyond_stems, beyond_time = None, [], None
    if beyond is not None:
        beyond_section = beyond_view(build, expected, beyond, root)
        infos = beyond["notebooks"]
        beyond_stems = [{"stem": s, "summary": Summary.of(beyond["comparisons"][s]).line(
                             every_kind=False, targets=True), "html": f"notebooks/{s}.html",
                         **infos[s]} for s in infos]
        beyond_time = sum(n["duration"] or 0.0 for n in infos.values())
        modes |= {n["quick"] for n in infos.values()}

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                             autoescape=True, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters["markup"] = lambda text: jinja2.utils.markupsafe.Markup(text)  # trusted
    template = env.get_template("report.html.j2")
    return template.render(
        summary=summary, tallies=tallies(summary), failures=failures, sections=sections,
        other=other, other_figures=other_figures, per_stem=per_stem, total_time=total_time,
        beyond=beyond_section, beyond_stems=beyond_stems, beyond_time=beyond_time,
        environment=environment,
        quick=True in modes, n_rows=sum(len(v) for v in comparisons.values()),
        volatile_start=jinja2.utils.markupsafe.Markup(VOLATILE_START),
        volatile_end=jinja2.utils.markupsafe.Markup(VOLATILE_END))


def build_report(build: Path | str | None = None, out: Path | str | None = None,
                 expected: Path | str | None = None,
                 environment: Mapping[str, Any] | None = None) -> Path:
    """Write the report into ``out`` (default ``<build>/report``); return its ``index.html``.

    The report is written into a temporary folder inside ``out`` and moved into place by
    renames: a failure leaves the report already there (or none), never half of one.

    Parameters
    ----------
    build : pathlib.Path or str, optional
        The build folder holding ``results/``, ``notebooks/`` and ``figures/`` (default: the
        checkout's ``build/``).
    out : pathlib.Path or str, optional
        The report's folder (default ``<build>/report``).
    expected : pathlib.Path or str, optional
        The folder of the expected files (default: the checkout's ``expected/``).
    environment : mapping, optional
        The header's facts (default: :func:`collect_environment` of the checkout holding
        ``expected``).

    Returns
    -------
    pathlib.Path
        ``<out>/index.html``.

    Raises
    ------
    ReportError
        If a stem of ``expected/`` has no results, no executed notebook or a missing figure,
        the scorecard (the section beyond the paper) no results, cards, executed notebook or
        figure, the design notebook no results or executed notebook, or a file cannot be
        read (every problem is named).
    FileNotFoundError
        If a folder is not given and no checkout is found.
    """
    build = Path(build) if build is not None else build_dir()
    out = Path(out) if out is not None else build / "report"
    expected = Path(expected) if expected is not None else expected_dir()
    stems = _stems(expected)
    problems = _check_inputs(build, expected, stems) + _check_beyond(build, expected)
    comparisons: dict[str, Sequence[ComparisonRow]] = {}
    notebooks: dict[str, dict[str, Any]] = {}
    beyond: dict[str, Any] = {"comparisons": {}, "notebooks": {}}
    if not problems:
        for stem in (*stems, *BEYOND_STEMS):
            where = (comparisons, notebooks) if stem in stems else (beyond["comparisons"],
                                                                    beyond["notebooks"])
            try:
                where[0][stem] = compare_stem(stem, build, expected).rows
                where[1][stem] = notebook_info(build / "notebooks" / f"{stem}.ipynb")
            except (OSError, ValueError) as exc:
                problems.append(f"{stem}: {exc}")
        try:
            beyond["cards"] = read_cards(build / "results" / f"{SCORECARD_CARDS}.csv")
        except (OSError, ValueError) as exc:
            problems.append(f"{SCORECARD}: {exc}")
    if problems:
        raise ReportError(problems)
    if environment is None:
        environment = collect_environment(expected.parent)
    html = render(build, expected, environment, notebooks, comparisons, beyond)

    out.mkdir(parents=True, exist_ok=True)
    partial = Path(tempfile.mkdtemp(prefix=".partial-", dir=out))
    previous = Path(tempfile.mkdtemp(prefix=".previous-", dir=out))
    try:
        (partial / "figures").mkdir()
        (partial / "notebooks").mkdir()
        for name in [*_figure_names(), *_other_figures(build, stems), SCORECARD_CARDS,
                     BEYOND.front.name]:
            for ext in ("png", "pdf"):
                src = build / "figures" / f"{name}.{ext}"
                if src.is_file():
                    shutil.copyfile(src, partial / "figures" / src.name)
        exporter = notebook_exporter()
        for stem in stems:
            art = next((a.anchor for a in ARTEFACTS
                        if any(stem in g.stems for g in a.grids)
                        or any(stem_of_figure(f.name, stems) == stem for f in a.figures)), "")
            export_notebook(exporter, build / "notebooks" / f"{stem}.ipynb",
                             partial / "notebooks" / f"{stem}.html",
                             f"../index.html#{art}" if art else "../index.html",
                             f"{stem}: executed notebook")
        for stem in BEYOND_STEMS:
            export_notebook(exporter, build / "notebooks" / f"{stem}.ipynb",
                             partial / "notebooks" / f"{stem}.html",
                             f"../index.html#{BEYOND_ANCHOR}",
                             f"{stem}: executed notebook (beyond the paper)")
        (partial / "index.html").write_text(html, encoding="utf-8")
        _swap_in(partial, out, previous)
    finally:
        shutil.rmtree(partial, ignore_errors=True)
        shutil.rmtree(previous, ignore_errors=True)
    return out / "index.html"


def _swap_in(partial: Path, out: Path, previous: Path) -> None:
    """Move the new ``figures/``, ``notebooks/`` and ``index.html`` from ``partial`` into
    ``out`` (each a rename; other files of ``out``, such as the tests' screenshot.png, stay),
    the old folders into ``previous``; if a rename fails, the old report is put back whole."""
    try:
        for name in ("figures", "notebooks"):
            if (out / name).exists():
                (out / name).rename(previous / name)
            (partial / name).rename(out / name)
        (partial / "index.html").replace(out / "index.html")
    except BaseException:
        for name in ("figures", "notebooks"):
            if (previous / name).exists():
                if (out / name).exists():
                    shutil.rmtree(out / name)  # the new one, which the old page does not show
                (previous / name).rename(out / name)
        raise


PROG = "python -m resetlab.paper.report"


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: write the reproduction report; 1 (naming each problem) if an input is missing.

    A bad argument (a ``--build`` or ``--expected`` that is not a folder, an ``--expected``
    holding no expected file, an ``--out`` that is a file, an option argparse refuses) or no
    checkout is one line on stderr with exit code 2, before anything is read.

    Parameters
    ----------
    argv : sequence of str, optional
        ``[--build DIR] [--out DIR] [--expected DIR]``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0 if the report was written, 1 if an input is missing or unreadable
        (every problem named, one per line), 2 for a bad argument or no checkout.

    Raises
    ------
    SystemExit
        With status 2 for arguments argparse refuses (one line), and 0 for ``--help``.
    """
    return run_command(PROG, _main, argv)


def _main(argv: Sequence[str]) -> int:
    p = CommandParser(prog=PROG, description=main.__doc__.splitlines()[0])
    p.add_argument("--build", default=None,
                   help="build directory holding results/, notebooks/ and figures/ "
                        "(default: build/ of the checkout)")
    p.add_argument("--out", default=None, help="output folder (default: BUILD/report)")
    p.add_argument("--expected", default=None,
                   help="folder of the paper's values (default: expected/ of the checkout)")
    args = p.parse_args(argv)
    for option, folder in (("--build", args.build), ("--expected", args.expected)):
        if folder is not None and (not folder or not Path(folder).is_dir()):
            raise UsageError(f"{option} {folder!r} is not a folder")
    if args.expected is not None and not any(Path(args.expected).glob("*.csv")):
        raise UsageError(f"--expected {args.expected!r} holds no expected file (*.csv)")
    if args.out is not None and (not args.out or (Path(args.out).exists()
                                                  and not Path(args.out).is_dir())):
        raise UsageError(f"--out {args.out!r} must name a folder")
    try:
        index = build_report(args.build, args.out, args.expected)
    except ReportError as exc:  # the build is incomplete: every problem, one per line
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {index}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
