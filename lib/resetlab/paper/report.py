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
  embedded, the markdown's formulas as HTML (:func:`math_to_html`, since no MathJax is loaded):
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
"""

from __future__ import annotations

import csv
import datetime
import math
import os
import platform
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata, resources
from pathlib import Path
from typing import Any

from .results import (
    EXAMPLE_STEMS,
    FAILING,
    INPUT,
    KINDS,
    KNOWN,
    PASS,
    REPRODUCED,
    UNCHANGED,
    ComparisonRow,
    Summary,
    build_dir,
    compare_stem,
    expected_dir,
    find_root,
)

__all__ = ["NOTEBOOK_ORDER", "ARTEFACTS", "SECTIONS", "BEYOND_STEMS", "ReportError",
           "templates_dir", "collect_environment", "tex_to_html", "math_to_html", "render",
           "build_report", "main"]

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

#: Packages whose versions the header gives (python comes first, from the interpreter).
PACKAGES = ("numpy", "scipy", "control", "numba", "matplotlib", "papermill", "nbconvert",
            "resetlab")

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


# -- the paper's structure ----------------------------------------------------------------------

@dataclass(frozen=True)
class Section:
    """A section of the paper, as the ``source`` column of ``expected/`` names it."""

    key: str
    title: str
    note: str = ""

    @property
    def heading(self) -> str:
        return {"project": "This project", "other": "Elsewhere"}.get(self.key, f"Sec. {self.key}")

    @property
    def anchor(self) -> str:
        return "sec-" + _slug(self.key)


@dataclass(frozen=True)
class FigureFile:
    """One of our figures: ``build/figures/<name>.png`` (and ``.pdf``), what it shows."""

    name: str
    shows: str
    title: str = ""


@dataclass(frozen=True)
class Grid:
    """One table of comparison cells laid out as the paper prints it.

    ``rows`` and ``cols`` are ``(key, label)`` pairs; a key on the ``quantity`` axis is a
    quantity, on the ``case`` axis a case number. Cells take rows of ``artefact`` from
    ``stems`` only.
    """

    stems: tuple[str, ...]
    rows: tuple[tuple[Any, str], ...]
    cols: tuple[tuple[Any, str], ...]
    row_axis: str = "quantity"
    title: str = ""

    def key(self, row: Any, col: Any) -> tuple[int, str]:
        """``(case, quantity)`` of a cell."""
        return (int(col), str(row)) if self.row_axis == "quantity" else (int(row), str(col))


@dataclass(frozen=True)
class Artefact:
    """A table or figure of the paper: its label (``Table II``, ``Fig. 3``), its section,
    its caption in words, and what reproduces it (grids of cells, or our figures)."""

    label: str
    section: str
    caption: str
    title: str = ""
    grids: tuple[Grid, ...] = ()
    figures: tuple[FigureFile, ...] = ()
    caption_note: str = ""

    @property
    def kind(self) -> str:
        return "table" if self.label.startswith("Table") else "figure"

    @property
    def anchor(self) -> str:
        return _slug(self.label)


SECTIONS = (
    Section("II", "System description and identification",
            "Fig. 1a is a photograph of the setup: it holds nothing to reproduce."),
    Section("III", "Control methodology",
            "Fig. 2 is the block diagram of the dual loop: it holds nothing to reproduce."),
    Section("IV-A", "Improving bandwidths using CgLp-based reset control"),
    Section("IV-B", "Error sensitivity and multiple resetting"),
    Section("IV-C", "Attenuating nonlinearities via shaping filter"),
    Section("V-A", "Experimental frequency responses",
            "The paper measures these on the stage; the hardware is not here, so each is "
            "compared twice: with the frequency-domain analysis (HOSIDF) of the calibrated "
            "model, and with the virtual experiment (the sampled loop simulated as the FPGA "
            "runs it, measured as a lab would)."),
    Section("V-B", "Tracking performance"),
    Section("project", "Checks of this project's own procedures",
            "Not statements of the paper: the calibration of the stage model that stands in "
            "for the paper's unpublished plant."),
    Section("other", "Statements whose source names no section of the paper"),
)

_CASES = tuple((c, f"Case {c}") for c in range(1, 8))
_HZ = " (Hz)"
_TABLE_VI_ROWS = (("phi_l", "φ<sub>l</sub> (deg)"), ("omega_b", "ω<sub>b</sub>" + _HZ),
                  ("pm", "PM (deg)"), ("gm", "GM (dB)"), ("omega_c", "ω<sub>c</sub>" + _HZ))
_TABLE_VII_HZ = (1, 5, 10, 20, 50, 100, 150, 200, 300)

#: The paper's tables and figures in the order they appear in it (figures reproduced by more
#: than one notebook list each of ours). Labels with markup are trusted HTML.
ARTEFACTS = (
    Artefact(
        "Fig. 1b", "II",
        "(b) Identified frequency response of the nanopositioning system G(s).",
        title="identified frequency response of the stage",
        figures=(
            FigureFile("plant_fig1b",
                       "The calibrated model that stands in for the identified response (the "
                       "paper publishes no model): three collocated modes near 711, 1150 and "
                       "2582 Hz, the anti-resonances interlacing them, and a phase lag that "
                       "starts well below the first resonance (the delay and the first-order "
                       "lag). Fitted to the 28 cells of Table VI, not to the paper's curve.",
                       "calibrated P-621.1CD model"),
            FigureFile("plant_sensitivity",
                       "This project's check of the calibration: how each Table VI cell moves "
                       "with +10 % of each model parameter, in units of the cell's tolerance. "
                       "Table VI pins down the gain, the delay with the lag and the first two "
                       "modes; the third mode and the damping ratios barely move it.",
                       "sensitivity of Table VI to the model parameters"),
        )),
    Artefact(
        "Fig. 3", "IV-A",
        "Frequency response from HOSIDF analysis of CgLp with phase lead of 5° (orange), "
        "10° (yellow), 15° (purple), and 20° (green). Dashed curves indicate the "
        "corresponding dominant third-harmonic components.",
        title="HOSIDF of the four CgLp designs",
        figures=(FigureFile(
            "cglp_hosidf_fig3",
            "First (solid) and third (dashed) harmonic of the four Table II designs "
            "(γ<sub>r</sub> = 0): |H<sub>1</sub>| stays within about −1 to +2 dB, its phase "
            "lead peaks above each design's crossover and grows with φ<sub>l</sub>, and "
            "|H<sub>3</sub>| grows with the phase lead, as in the paper."),)),
    Artefact(
        "Fig. 4", "IV-A",
        "Simulated open-loop frequency response for Case 1 (blue), Case 2 (orange), Case 3 "
        "(yellow), Case 4 (purple), and Case 5 (green). Dashed curves indicate the "
        "corresponding dominant third-harmonic components.",
        title="simulated open loops",
        figures=(FigureFile(
            "open_loop_fig4",
            "L<sub>1</sub> (solid) and L<sub>3</sub> (dashed) of Cases 1-5 on the calibrated "
            "model, with the controllers this project tuned by the paper's procedure (the "
            "paper's simulated controllers are not published). The tuning ends on the PM and "
            "GM bounds at crossovers a few per cent above the paper's (Table III)."),)),
    Artefact(
        "Table II", "IV-A", "CgLp frequencies tuned corresponding to desired phase leads.",
        title="CgLp frequencies",
        grids=(Grid(("cglp_hosidf",),
                    (("phi_l", "φ<sub>l</sub> (deg)"), ("omega_l", "ω<sub>l</sub>" + _HZ),
                     ("omega_r", "ω<sub>r</sub>" + _HZ), ("omega_f", "ω<sub>f</sub>" + _HZ)),
                    tuple((c, f"Case {c}") for c in range(2, 6))),)),
    Artefact(
        "Table III", "IV-A", "Simulated open-loop frequency response characteristics.",
        title="simulated open-loop characteristics",
        grids=(Grid(("open_loop",), _TABLE_VI_ROWS[:4], _CASES,
                    title="this project's tuning on the calibrated model"),)),
    Artefact(
        "Fig. 5", "IV-B",
        "Simulated closed-loop frequency response S<sub>er</sub>(s) for Case 1 (orange), "
        "Case 2 (orange), Case 3 (yellow), Case 4 (purple), Case 5 (green), Case 6 (purple, "
        "dotted), and Case 7 (green, dotted).",
        title="simulated error sensitivity",
        caption_note="Case 1 is orange in the paper's caption, as printed.",
        figures=(FigureFile(
            "sensitivity_fig5",
            "Pseudo-sensitivity (thick), S<sub>er,1</sub> (thin) and S<sub>er,3</sub> (dashed) "
            "of the seven tuned loops, the 80-160 Hz band in grey and, in light blue, where "
            "more than two resets per period are predicted. The reset cases lie below Case 1 "
            "at low frequency, Cases 4 and 5 rise above it in 80-160 Hz and the shaped Cases "
            "6 and 7 come back near it; on these tuned loops the peak reaches a little above "
            "6 dB (a known deviation, below)."),)),
    Artefact(
        "Fig. 6", "IV-B",
        "Simulated sinusoidal response at 80 Hz for reset controller: without shaping filter "
        "(top plot) - Case 4 (purple) and Case 5 (green), and with shaping filter (bottom "
        "plot) - Case 6 (purple) and Case 7 (green).",
        title="sinusoidal response at 80 Hz",
        figures=(
            FigureFile(
                "multiple_reset_fig6",
                "The steady-state error at 80 Hz from the sampled-loop simulation (30 µs, as "
                "on the FPGA), resets marked: six per period for Cases 4 and 5 without the "
                "shaping filter, two for Cases 6 and 7 with it (e<sub>s</sub> dashed), as the "
                "paper says. N<sub>r</sub> is the pseudo-sensitivity's prediction; it misses "
                "Case 4's multiple resets."),
            FigureFile(
                "multiple_reset_resets_scan",
                "Resets per period over 20-300 Hz, simulated (markers) and predicted "
                "(N<sub>r</sub>, lines): without shaping, multiple resets up to about "
                "100-140 Hz; with shaping, two at every frequency.",
                "resets per period, 20-300 Hz"),
        )),
    Artefact(
        "Fig. 7", "IV-C", "Frequency response of tuned shaping filter C<sub>s</sub>(s) (black).",
        title="the shaping filter",
        figures=(
            FigureFile(
                "shaping_filter_fig7",
                "C<sub>s</sub> of Case 6 (solid) and Case 7 (dashed) from the Table IV "
                "parameters, with the fractional term replaced by its second-order rational "
                "fit: a phase lag below 200 Hz (shaded) and little phase at the crossover."),
            FigureFile(
                "shaping_filter_fractional_fit",
                "The fractional lead-lag C<sub>L</sub> of Table IV and its second-order "
                "rational fit (the paper's invfreqs step): the relative error stays 70 dB or "
                "more below the curves.",
                "the fractional term and its rational fit"),
        )),
    Artefact(
        "Fig. 8", "IV-C",
        "HOSIDF-based frequency response of higher-order harmonics: without shaping filter - "
        "Case 4 (purple, dashed) and Case 5 (green, dashed), and with shaping filter - Case 6 "
        "(purple, dash-dot) and Case 7 (green, dash-dot).",
        title="higher-order harmonics with and without shaping",
        figures=(FigureFile(
            "shaping_filter_fig8",
            "|H<sub>3</sub>| without (dashed) and with (dash-dot) the shaping filter: lower "
            "below 200 Hz with C<sub>s</sub>, unchanged above, as in the paper."),)),
    Artefact(
        "Table IV", "IV-C", "Shaping filter parameters tuned for Cases 6 and 7.",
        title="shaping filter parameters",
        grids=(Grid(("shaping_filter",), ((6, "Case 6"), (7, "Case 7")),
                    (("phi_l", "φ<sub>l</sub> (deg)"), ("omega_L", "ω<sub>L</sub>" + _HZ),
                     ("omega_H", "ω<sub>H</sub>" + _HZ), ("lambda", "λ"), ("Q", "Q")),
                    row_axis="case"),)),
    Artefact(
        "Table V", "V-A", "Tracking controller parameters for experimental implementation.",
        title="tracking controller parameters",
        grids=(Grid(("open_loop",),
                    (("k_p", "k<sub>p</sub>"), ("omega_i", "ω<sub>i</sub>" + _HZ),
                     ("omega_N1", "ω<sub>N<sub>1</sub></sub>" + _HZ), ("Q_11", "Q<sub>11</sub>"),
                     ("Q_12", "Q<sub>12</sub>"), ("omega_N2", "ω<sub>N<sub>2</sub></sub>" + _HZ),
                     ("Q_21", "Q<sub>21</sub>"), ("Q_22", "Q<sub>22</sub>"),
                     ("omega_lpf", "ω<sub>lpf</sub>" + _HZ)), _CASES),)),
    Artefact(
        "Fig. 9", "V-A",
        "Experimental open-loop frequency response for Case 1 (blue), Case 2 (orange), Case 3 "
        "(yellow), Case 4 (purple), and Case 5 (green).",
        title="experimental open loops",
        figures=(
            FigureFile(
                "open_loop_fig9",
                "L<sub>1</sub> (solid) and L<sub>3</sub> (dashed) with the Table V controllers "
                "on the calibrated model: the predicted counterpart of the measured curves, "
                "crossovers rising with the phase lead from Case 1 to Case 4.",
                "HOSIDF prediction"),
            FigureFile(
                "virtual_experiment_fig9",
                "L = Y<sub>1</sub>/E<sub>1</sub> measured on the virtual experiment (first "
                "harmonics of steady-state sine responses of the sampled loop): the markers "
                "follow the HOSIDF prediction (lines); crosses mark frequencies with more than "
                "two resets per period.",
                "measured on the virtual experiment"),
        )),
    Artefact(
        "Fig. 10", "V-A",
        "Experimental closed-loop frequency response T<sub>yr</sub>(s) for Case 1 (blue), "
        "Case 2 (orange), Case 3 (yellow), Case 4 (purple), and Case 5 (green).",
        title="experimental closed loops",
        figures=(
            FigureFile(
                "closed_loop_fig10",
                "T<sub>yr</sub> with the Table V controllers (first harmonic solid, third "
                "dashed) and the ±3 dB lines: every case keeps its closed-loop bandwidth "
                "ω<sub>c</sub> beyond the first resonance, as the paper reports.",
                "HOSIDF prediction"),
            FigureFile(
                "virtual_experiment_fig10",
                "T<sub>yr</sub> = Y<sub>1</sub>/R<sub>1</sub> measured on the virtual "
                "experiment against the HOSIDF prediction.",
                "measured on the virtual experiment"),
        )),
    Artefact(
        "Fig. 11", "V-A",
        "Experimental closed-loop frequency response T<sub>yr</sub>(s) for Case 1 (blue), "
        "Case 2 (orange), Case 3 (yellow), Case 4 (purple), Case 5 (green), Case 6 (purple, "
        "dotted), and Case 7 (green, dotted).",
        title="experimental error sensitivity",
        caption_note="So the paper's caption reads; the text and the figure are the error "
                     "sensitivity S<sub>er</sub>.",
        figures=(
            FigureFile(
                "sensitivity_fig11",
                "Error sensitivity with the Table V controllers: the reset cases lie below "
                "Case 1 over most of 1-80 Hz, the 15 and 20 deg cases rise above it in "
                "80-160 Hz (grey), the shaping filter brings them back near it, and every peak "
                "stays below 6 dB.",
                "HOSIDF prediction"),
            FigureFile(
                "virtual_experiment_fig11",
                "S<sub>er</sub> = E<sub>1</sub>/R<sub>1</sub> measured on the virtual "
                "experiment (top) and the peak error relative to Case 1 (bottom, markers "
                "measured, lines predicted): the 80-160 Hz rise of Cases 4 and 5 and its "
                "mitigation by the shaping filter show in the sampled loop too.",
                "measured on the virtual experiment"),
        )),
    Artefact(
        "Table VI", "V-A", "Experimental open and closed-loop frequency response characteristics.",
        title="experimental open- and closed-loop characteristics",
        grids=(Grid(("open_loop", "closed_loop"), _TABLE_VI_ROWS, _CASES,
                    title="(a) frequency-domain analysis (HOSIDF) of the calibrated model"),
               Grid(("virtual_experiment",), _TABLE_VI_ROWS[1:], _CASES,
                    title="(b) measured on the virtual experiment"))),
    Artefact(
        "Fig. 12", "V-B",
        "Experimental triangular reference tracking output (top plot) and error (bottom plot) "
        "without phase delay compensation for Case 1 (blue), Case 2 (orange), Case 3 (yellow), "
        "Case 4 (purple), and Case 5 (green): (a) 50 Hz, and (b) 100 Hz.",
        title="triangular tracking at 50 and 100 Hz",
        figures=(FigureFile(
            "tracking_fig12",
            "Triangles at 50 and 100 Hz tracked by the simulated sampled loop on the virtual "
            "stage (the plant behind the actuator's hysteresis, with sensor noise), without "
            "delay compensation: the output lags the reference and the error is nearly square. "
            "The paper gives neither the triangle amplitude, the hysteresis nor the sensor "
            "noise: they are calibrated on Case 1 (Table VII)."),)),
    Artefact(
        "Table VII", "V-B",
        "RMS tracking error (µm) for different triangular reference frequencies.",
        title="RMS tracking error",
        grids=(Grid(("tracking",), tuple((f"rms_error_at_{f}hz", f"{f} Hz")
                                         for f in _TABLE_VII_HZ), _CASES,
                    title="frequency of the triangle × case; µm"),),
        figures=(FigureFile(
            "tracking_table7_growth",
            "Not a figure of the paper: Table VII per case against frequency, the paper beside "
            "the linear stage (the plant and white noise alone) and the default virtual stage "
            "(with the actuator's small-signal hysteresis, calibrated on Case 1 at 100, 20 and "
            "1 Hz). The hysteresis lifts the 5-20 Hz errors to the paper's level and flattens "
            "their growth; the reset cases' 1 Hz floor stays above the paper's."),)),
)

_SECTION_OF_TABLE = {a.label: a.section for a in ARTEFACTS}

# -- beyond the paper: the controller benchmark (the scorecard notebook) ------------------------

#: The section's anchor and title.
BEYOND_ANCHOR, BEYOND_TITLE = "beyond-the-paper", "Beyond the paper: the controller benchmark"

@dataclass(frozen=True)
class ScoreColumn:
    """A column of the scorecard's tables: a quantity of the cards, or two (``from``, ``to``)
    shown as a band."""

    quantities: tuple[str, ...]
    label: str


def _cols(*pairs: tuple[Any, str]) -> tuple[ScoreColumn, ...]:
    return tuple(ScoreColumn(q if isinstance(q, tuple) else (q,), label) for q, label in pairs)


#: The scorecard's measures, one table per group: (title, what the group is (trusted HTML),
#: its columns). A quantity of the cards in no group is shown in a last table of its own.
SCORE_GROUPS = (
    ("Margins",
     "L<sub>1</sub> on 10-5000 Hz, crossings refined (open_loop); ω<sub>c</sub>: where "
     "|T<sub>yr,1</sub>| leaves ±3 dB (closed_loop). The paper's bounds: PM ≥ 60 deg, "
     "GM ≥ 6 dB.",
     _cols(("omega_b", "ω<sub>b</sub>"), ("pm", "PM"), ("gm", "GM"), ("omega_c", "ω<sub>c</sub>"))),
    ("Sensitivity",
     "On 1-2000 Hz (sensitivity): the peaks of |S<sub>er,1</sub>| and of the "
     "pseudo-sensitivity (odd harmonics up to the ninth; the paper's bound 6 dB), then the "
     "pseudo-sensitivity in 80-160 Hz, where the paper's reset cases rise above the linear "
     "baseline: its peak, its mean on a log-frequency axis, its largest excess over paper "
     "Case 1 and the share of the band above Case 1.",
     _cols(("peak_s_er1", "peak |S<sub>er,1</sub>|"),
           ("peak_pseudo_sensitivity", "peak pseudo-sensitivity"),
           ("band_peak_pseudo_sensitivity", "80-160 Hz: peak"),
           ("band_mean_pseudo_sensitivity", "80-160 Hz: mean"),
           ("band_excess_over_case1", "80-160 Hz: excess over Case 1"),
           ("band_share_above_case1", "80-160 Hz: share above Case 1"))),
    ("Resets per period, 20-300 Hz",
     "Simulated on the sampled loop (30 µs) and predicted by the pseudo-sensitivity "
     "(multiple_reset): the largest count and the band with more than two; a linear loop "
     "never resets.",
     _cols(("max_simulated_resets_per_period", "simulated: largest"),
           (("simulated_multiple_resets_from", "simulated_multiple_resets_to"),
            "simulated: more than 2"),
           ("max_predicted_resets_per_period", "predicted: largest"),
           (("predicted_multiple_resets_from", "predicted_multiple_resets_to"),
            "predicted: more than 2"),
           ("share_agreeing", "share where they agree"))),
    ("Table VII on the virtual stage",
     "RMS error of triangles at the paper's nine frequencies on the tracking notebook's "
     "virtual stage (the actuator's hysteresis and sensor noise), its triangle amplitude, "
     "hysteresis and noise calibrated on paper Case 1.",
     _cols(*((f"rms_error_at_{f}hz", f"{f} Hz") for f in _TABLE_VII_HZ))),
    ("Robustness",
     "The controller held fixed on 125 plants (first resonance ±10 %, delay ±20 %, gain "
     "±20 %): unstable variants, and the worst PM, GM and predicted resets per period over "
     "the stable ones (hover a cell for the plant).",
     _cols(("robust_n_plants", "plants"), ("robust_n_unstable", "unstable"),
           ("robust_worst_pm", "worst PM"), ("robust_worst_gm", "worst GM"),
           ("robust_worst_predicted_resets_per_period", "worst predicted resets"))),
)
#: Cards quantities the tables state once instead (the same for every controller).
_SCORE_COMMON = ("triangle_amplitude", "noise_std", "hysteresis_width_ratio")


# -- helpers ------------------------------------------------------------------------------------

def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def templates_dir() -> Path:
    """The folder holding the report's template, its CSS and the notebook template.

    Returns
    -------
    pathlib.Path
        The package's ``resetlab/paper/templates`` folder.
    """
    return Path(str(resources.files("resetlab.paper") / "templates"))


def _printed_values(path: Path) -> dict[tuple[str, int, str], str]:
    """The paper's values exactly as ``expected/<stem>.csv`` prints them (``0.0010``)."""
    with path.open(newline="") as fh:
        return {(r["artefact"].strip(), int(r["case"]), r["quantity"].strip()): r["value"].strip()
                for r in csv.DictReader(fh)}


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


def _png_size(path: Path) -> tuple[int, int]:
    """Width and height of a PNG (from its IHDR chunk)."""
    with path.open("rb") as fh:
        head = fh.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise ValueError(f"{path}: not a PNG file")
    return struct.unpack(">II", head[16:24])


_SECTION_RE = re.compile(r"\bSec\. ([IVX]+(?:-[A-Z])?)")
_TABLE_RE = re.compile(r"\bTable ([IVX]+)\b")


def _section_of(source: str) -> str:
    """The section a row's ``source`` names (``Sec. IV-A: ...``, ``Table VI: ...``)."""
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


def _split_top_level(text: str, sep: str) -> tuple[str, str]:
    """``text`` split at the first ``sep`` outside parentheses (``(text, "")`` if none)."""
    depth = 0
    for i, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0 and text.startswith(sep, i):
            return text[:i], text[i + len(sep):]
    return text, ""


def _statement(source: str) -> tuple[str, str]:
    """A claim's statement (its source without the leading ``Sec. X (...):`` location) and,
    for a known deviation, the reason that follows it after the first ``;``."""
    known = source.startswith(KNOWN + ":")
    text = source.removeprefix(KNOWN + ":").strip()
    head, sep, rest = text.partition(": ")
    statement = rest if sep and len(head) < 60 else text
    if not known:
        return statement, ""
    claim, reason = _split_top_level(statement, "; ")
    return claim, reason


# -- the view of one compared row ---------------------------------------------------------------

_KIND_CLASS = {REPRODUCED: "reproduced", INPUT: "input", KNOWN: "known"}
_VERDICT_WORDS = {PASS: "pass", UNCHANGED: "unchanged", "FAIL": "FAIL", "MOVED": "MOVED",
                  "RECOVERED": "RECOVERED", "missing": "missing"}


@dataclass
class Cell:
    """One expected row as the page shows it (strings ready for the template)."""

    stem: str
    row: ComparisonRow
    printed: str
    anchor: str = ""
    marker: str = ""
    marker_anchor: str = ""
    statement: str = ""
    why: str = ""
    root: str = ""  # the checkout's path, left out of messages (they name expected/ files)
    sig: bool = False  # numbers in significant digits (targets of 0 with tiny tolerances)

    @property
    def expected(self):
        return self.row.expected

    @property
    def key(self) -> str:
        e = self.expected
        return f"{self.stem}|{e.artefact}|{e.case}|{e.quantity}"

    @property
    def kind(self) -> str:
        return self.expected.kind

    @property
    def kind_class(self) -> str:
        return _KIND_CLASS[self.kind]

    @property
    def verdict(self) -> str:
        return self.row.verdict

    @property
    def failed(self) -> bool:
        return self.row.failed

    @property
    def css(self) -> str:
        return f"kind-{self.kind_class}" + (" failed" if self.failed else "")

    @property
    def verdict_words(self) -> str:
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
        return self._show(self.expected.value) if self.expected.unit == "verdict" else self.printed

    @property
    def ours(self) -> str:
        return self._show(self.row.reproduced)

    @property
    def difference(self) -> str:
        d = self.row.difference
        if d is None or self.expected.unit == "verdict":
            return ""
        if self.sig:
            text = _significant(d)
            return text if text == "0" or text.startswith("-") else "+" + text
        return _signed(d, self._places)

    @property
    def tolerance(self) -> str:
        if self.expected.unit == "verdict":
            return ""
        tol = self.expected.tolerance
        return "±" + (_significant(tol) if self.sig else _fixed(tol, self._places))

    @property
    def pinned(self) -> str:
        e = self.expected
        if e.pinned is None:
            return ""
        text = self._show(e.pinned)
        if e.pinned_tolerance:
            text += " ±" + _fixed(e.pinned_tolerance, self._places)
        return text

    @property
    def unit(self) -> str:
        u = self.expected.unit
        return "" if u in ("1", "verdict") else u.replace("um", "µm")

    @property
    def note(self) -> str:
        return self.row.note

    @property
    def reason(self) -> str:
        """A known deviation's reason (its source without ``known deviation:``)."""
        src = self.expected.source
        return src.removeprefix(KNOWN + ":").strip() if self.kind == KNOWN else ""

    @property
    def label(self) -> str:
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


@dataclass
class GridView:
    grid: Grid
    artefact: Artefact
    header: list[str]
    body: list[tuple[str, list[Cell | None]]]
    notes: list[dict[str, Any]] = field(default_factory=list)


_NUMBER = re.compile(r"(\d+(?:\.\d+)?)")


def _merge_texts(texts: Sequence[str]) -> str:
    """One text for texts that differ only in their numbers: each varying number becomes the
    members' values joined by ``/``, in the members' order (``PM 60.3/61.6 deg``)."""
    unique = list(dict.fromkeys(texts))
    if len(unique) == 1:
        return unique[0]
    parts = [_NUMBER.split(t) for t in texts]
    merged = []
    for i, piece in enumerate(parts[0]):
        values = [p[i] for p in parts]
        merged.append(piece if len(set(values)) == 1 else "/".join(values))
    return "".join(merged)


def _grid_view(artefact: Artefact, grid: Grid, cells: dict[tuple[str, int, str], Cell],
               used: set[str], index: int) -> GridView:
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
    # footnotes: known deviations grouped by reason (reasons that differ only in their numbers
    # are one footnote), and the rows whose source says more than the table's usual source
    # (e.g. the calibration cells of Table VII)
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
            text = _merge_texts([c.reason for c in members])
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


# -- environment (the volatile header) ----------------------------------------------------------

def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True,
                             timeout=30, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def collect_environment(root: Path | str | None = None) -> dict[str, Any]:
    """Date, git commit and state, package versions and the machine (the report's header).

    Parameters
    ----------
    root : pathlib.Path or str, optional
        The checkout whose git commit is read (default: :func:`find_root`'s).

    Returns
    -------
    dict
        ``date`` (UTC), ``commit`` (None outside git), ``dirty`` and ``changed`` (the
        number of changed files), ``versions`` (``(name, version)`` pairs, Python first) and
        ``machine`` (platform, CPU, CPU count, interpreter).

    Raises
    ------
    FileNotFoundError
        If ``root`` is None and no checkout is found.
    """
    root = Path(root) if root is not None else find_root()
    head = _git(root, "rev-parse", "HEAD")
    status = _git(root, "status", "--porcelain") if head else None
    changed = [line for line in (status or "").splitlines() if line.strip()]
    versions = [("python", platform.python_version())]
    for name in PACKAGES:
        try:
            versions.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            versions.append((name, "not installed"))
    return {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "commit": head.strip() if head else None,
        "dirty": bool(changed),
        "changed": len(changed),
        "versions": versions,
        "machine": {"platform": platform.platform(), "cpu": _cpu_model(),
                    "cpu_count": os.cpu_count() or 0,
                    "python": sys.executable},
    }


# -- inputs ---------------------------------------------------------------------------------------

def _stems(expected: Path) -> list[str]:
    found = sorted(p.stem for p in expected.glob("*.csv") if p.stem not in EXAMPLE_STEMS)
    order = {s: i for i, s in enumerate(NOTEBOOK_ORDER)}
    return sorted(found, key=lambda s: (order.get(s, len(order)), s))


def _notebook_info(path: Path) -> dict[str, Any]:
    import nbformat

    nb = nbformat.read(path, as_version=4)
    pm = nb.metadata.get("papermill", {})
    params = pm.get("parameters", {})
    return {"duration": pm.get("duration"), "quick": params.get("quick"),
            "start": pm.get("start_time"), "kernel": nb.metadata.get("kernelspec", {})
            .get("name"),
            "parameters": {k: v for k, v in params.items() if k != "out_dir"}}


def _figure_names() -> list[str]:
    return [f.name for a in ARTEFACTS for f in a.figures]


def _stem_of_figure(name: str, stems: Sequence[str]) -> str | None:
    """The notebook that writes ``<stem>_<what>.png`` (the longest matching stem)."""
    found = [s for s in stems if name.startswith(s + "_")]
    return max(found, key=len) if found else None


def _other_figures(build: Path, stems: Sequence[str]) -> list[str]:
    """Figures in ``build/figures/`` of the stems that no artefact shows (shown at the end)."""
    known = set(_figure_names())
    return sorted(p.stem for p in (build / "figures").glob("*.png")
                  if p.stem not in known and _stem_of_figure(p.stem, stems))


def _figure_view(f: FigureFile, build: Path, stems: Sequence[str]) -> dict[str, Any]:
    width, height = _png_size(build / "figures" / f"{f.name}.png")
    pdf = build / "figures" / f"{f.name}.pdf"
    return {"file": f, "png": f"figures/{f.name}.png",
            "pdf": f"figures/{f.name}.pdf" if pdf.is_file() else None,
            "width": width, "height": height, "stem": _stem_of_figure(f.name, stems)}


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
        stem = _stem_of_figure(name, stems)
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
    executed notebook and figure, and the executed design notebook (rendered beside it)."""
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
        for rel, what in ((f"results/{stem}.csv", "no results"),
                          (f"notebooks/{stem}.ipynb", "no executed notebook")):
            if not (build / rel).is_file():
                problems.append(f"{stem}: {what} at {build / rel}: run it first "
                                f"(make nb-{stem}, or make all)")
    return problems


CARDS_HEADER = ("controller", "quantity", "value", "unit", "note")


def _read_cards(path: Path) -> dict[str, dict[str, tuple[float, str, str]]]:
    """``{controller: {quantity: (value, unit, note)}}`` of a cards CSV, in file order
    (:func:`resetlab.paper.scorecard.write_scorecards_csv`)."""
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


def _unit_label(unit: str) -> str:
    return "" if unit == "1" else f" ({unit.replace('um', 'µm')})"


def _score_cell(cards: dict, name: str, col: ScoreColumn) -> dict[str, str]:
    """One cell of the scorecard's tables: its text and the card's note (the tooltip)."""
    from .scorecard import _show

    got = [cards[name].get(q) for q in col.quantities]
    if any(g is None for g in got):
        return {"text": "–", "note": ""}
    if len(got) == 2:  # a band (from, to); nan: none
        lo, hi = got[0][0], got[1][0]
        text = "none" if math.isnan(lo) or math.isnan(hi) else f"{lo:.0f}-{hi:.0f}"
        return {"text": text, "note": ""}
    value, unit, note = got[0]
    text = _show(value, unit)
    return {"text": "–" if text == "-" else text.replace("-", "−"), "note": note}


def _score_tables(cards: dict) -> list[dict[str, Any]]:
    """The cards as one table per group of :data:`SCORE_GROUPS`: a row per controller, a column
    per measure (its unit in its name)."""
    names = list(cards)
    units: dict[str, str] = {}
    for card in cards.values():
        for q, (_, unit, _) in card.items():
            units.setdefault(q, unit)
    groups = [(title, what, [c for c in cols if all(q in units for q in c.quantities)])
              for title, what, cols in SCORE_GROUPS]
    listed = {q for _, _, cols in SCORE_GROUPS for c in cols for q in c.quantities}
    rest = [ScoreColumn((q,), q) for q in units if q not in listed and q not in _SCORE_COMMON]
    if rest:
        groups.append(("Other measures", "", rest))
    tables = []
    for title, what, cols in groups:
        if not cols:
            continue
        header = [c.label + _unit_label(units[c.quantities[0]]) for c in cols]
        rows = [{"name": n, "controller": i == len(names) - 1,
                 "cells": [_score_cell(cards, n, c) for c in cols]} for i, n in enumerate(names)]
        tables.append({"title": title, "what": what, "header": header, "rows": rows,
                       "anchor": "score-" + _slug(title)})
    return tables


def _score_common(cards: dict) -> str:
    """The calibration every card shares, in words (``triangle amplitude 0.1316 µm, sensor
    noise 0.96 nm``), or ''."""
    last = cards[list(cards)[-1]]
    parts = []
    if "triangle_amplitude" in last:
        parts.append(f"triangle amplitude {last['triangle_amplitude'][0]:.4f} µm")
    if "noise_std" in last:
        parts.append(f"sensor noise {1e3 * last['noise_std'][0]:.2f} nm")
    if "hysteresis_width_ratio" in last:
        parts.append(f"actuator hysteresis {100 * last['hysteresis_width_ratio'][0]:.2f} % wide")
    return ", ".join(parts)


# -- the notebooks' formulas without MathJax ------------------------------------------------------

_GREEK = {name: chr(code) for name, code in (
    ("alpha", 0x3B1), ("beta", 0x3B2), ("gamma", 0x3B3), ("delta", 0x3B4), ("epsilon", 0x3B5),
    ("zeta", 0x3B6), ("eta", 0x3B7), ("theta", 0x3B8), ("kappa", 0x3BA), ("lambda", 0x3BB),
    ("mu", 0x3BC), ("nu", 0x3BD), ("xi", 0x3BE), ("pi", 0x3C0), ("rho", 0x3C1), ("sigma", 0x3C3),
    ("tau", 0x3C4), ("phi", 0x3C6), ("varphi", 0x3C6), ("chi", 0x3C7), ("psi", 0x3C8),
    ("omega", 0x3C9), ("Gamma", 0x393), ("Delta", 0x394), ("Theta", 0x398), ("Lambda", 0x39B),
    ("Sigma", 0x3A3), ("Phi", 0x3A6), ("Psi", 0x3A8), ("Omega", 0x3A9))}
_SYMBOLS = {"angle": "∠", "circ": "°", "pm": "±", "mp": "∓", "approx": "≈", "sim": "∼",
            "le": "≤", "leq": "≤", "ge": "≥", "geq": "≥", "ne": "≠", "neq": "≠", "cdot": "·",
            "times": "×", "infty": "∞", "sum": "∑", "prod": "∏", "int": "∫", "partial": "∂",
            "to": "→", "rightarrow": "→", "in": "∈", "ldots": "…", "dots": "…",
            "qquad": "\u2003\u2003", "quad": "\u2003", ",": "\u2009", ";": "\u2005", " ": " ",
            "!": "", "{": "{", "}": "}", "%": "%", "$": "$", "_": "_", "|": "‖", "left": "",
            "right": "", "big": "", "Big": ""}
_CALLIGRAPHIC = {"R": "ℛ", "F": "ℱ", "L": "ℒ", "H": "ℋ", "B": "ℬ", "E": "ℰ", "M": "ℳ"}
_UPRIGHT = ("mathrm", "text", "operatorname", "mathit", "mathbf", "textrm")
_FUNCTIONS = ("sin", "cos", "tan", "exp", "log", "ln", "max", "min", "arg", "det", "lim")


def _tex_group(tex: str, i: int) -> tuple[str, int]:
    """The HTML of the atom of ``tex`` at ``i`` (a ``{...}`` group, a macro or a character)
    and the index after it."""
    import html

    if i >= len(tex):
        return "", i
    ch = tex[i]
    if ch == "{":
        depth, j = 1, i + 1
        while j < len(tex) and depth:
            depth += {"{": 1, "}": -1}.get(tex[j], 0)
            j += 1
        return tex_to_html(tex[i + 1:j - 1]), j
    if ch == "\\":
        m = re.match(r"\\([A-Za-z]+|.)", tex[i:])
        name = m.group(1) if m else ""
        j = i + len(name) + 1
        if name in _GREEK:
            return _GREEK[name], j
        if name in _SYMBOLS:
            return _SYMBOLS[name], j
        if name in _FUNCTIONS:
            return f'<span class="up">{name}</span>', j
        if name == "frac":
            num, j = _tex_group(tex, j)
            den, j = _tex_group(tex, j)
            return f"({num})/({den})", j
        if name in ("mathcal", "mathscr"):
            arg, j = _tex_group(tex, j)
            return "".join(_CALLIGRAPHIC.get(c, c) for c in arg), j
        if name in _UPRIGHT:
            arg, j = _tex_group(tex, j)
            return f'<span class="up">{arg}</span>', j
        if name in ("sqrt",):
            arg, j = _tex_group(tex, j)
            return f"√({arg})", j
        return html.escape(name), j
    if ch in "_^":
        if tex.startswith("^\\circ", i):
            return "°", i + 6
        arg, j = _tex_group(tex, i + 1)
        tag = "sub" if ch == "_" else "sup"
        return f"<{tag}>{arg}</{tag}>", j
    if ch == "-":
        return "\u2212", i + 1
    return html.escape(ch), i + 1


def tex_to_html(tex: str) -> str:
    r"""The simple TeX of the notebooks' markdown as HTML, for pages that load no MathJax.

    Greek letters, sub- and superscripts, fractions and common symbols are converted; an
    unknown command is kept as its escaped name.

    Parameters
    ----------
    tex : str
        The formula, without its dollar signs.

    Returns
    -------
    str
        HTML text.

    Examples
    --------
    >>> tex_to_html(r"\omega_b")
    'ω<sub>b</sub>'
    >>> tex_to_html(r"S_{er,1} = 1/(1 + L_1)")
    'S<sub>er,1</sub> = 1/(1 + L<sub>1</sub>)'
    """
    out, i = [], 0
    while i < len(tex):
        piece, i = _tex_group(tex, i)
        out.append(piece)
    return "".join(out)


# code, preformatted text and every tag (a heading's id attribute repeats its text, formulas
# included) are kept; the formulas of the text between tags are converted
_CODE_OR_MATH = re.compile(r"(<code\b.*?</code>|<pre\b.*?</pre>|<[^<>]*>)|\$\$(.+?)\$\$"
                           r"|(?<![\\$])\$([^$\n]+?)\$", re.S)


def math_to_html(rendered: str) -> str:
    """Rendered markdown (HTML) with its ``$...$`` and ``$$...$$`` formulas as HTML spans.

    Code spans and blocks, and the tags' attributes, are left as they are. nbconvert's
    markdown filter keeps formulas as TeX for MathJax, which the rendered notebooks do not
    load.

    Parameters
    ----------
    rendered : str
        HTML rendered from markdown.

    Returns
    -------
    str
        The same HTML, each formula a ``<span class="math">`` (``math display`` for
        ``$$...$$``) of :func:`tex_to_html`'s output.

    Examples
    --------
    >>> math_to_html("<p>gain $k_p$, <code>$x$</code></p>")
    '<p>gain <span class="math">k<sub>p</sub></span>, <code>$x$</code></p>'
    >>> math_to_html('<h3 id="term-$C_L$">term $C_L$</h3>')
    '<h3 id="term-$C_L$">term <span class="math">C<sub>L</sub></span></h3>'
    """
    import html

    def replace(m: re.Match) -> str:
        if m.group(1):
            return m.group(1)
        if m.group(2) is not None:
            tex = html.unescape(m.group(2).strip())
            return f'<span class="math display">{tex_to_html(tex)}</span>'
        return f'<span class="math">{tex_to_html(html.unescape(m.group(3)))}</span>'

    return _CODE_OR_MATH.sub(replace, rendered)


# -- the report -----------------------------------------------------------------------------------

def _exporter() -> Any:
    """nbconvert's HTML exporter with the report's notebook template; one serves every
    notebook of a report (each new one would compile the templates again)."""
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="resetlab_notebook",
                            extra_template_basedirs=[str(templates_dir())],
                            embed_images=True)
    exporter.register_filter("resetlab_math", math_to_html)
    return exporter


def _export_notebook(exporter: Any, path: Path, target: Path, back: str, title: str) -> None:
    body, _ = exporter.from_filename(str(path), resources={"resetlab": {"back": back,
                                                                         "title": title}})
    target.write_text(body, encoding="utf-8")


def _tallies(summary: Summary) -> list[dict[str, Any]]:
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


def _counts(cells: Iterable[Cell]) -> dict[str, int]:
    out = {"reproduced": 0, "input": 0, "known": 0, "failed": 0}
    for c in cells:
        out["failed" if c.failed else c.kind_class] += 1
    return out


#: Captions of the scorecard's target rows that no grid holds, by artefact.
_BEYOND_CAPTIONS = {
    "Case 8 (default spec)": "Case 8 (default spec only): its card against the design "
                             "notebook's refined values, and the design's constraints on the "
                             "card",
}


def _beyond_spec(info: Mapping[str, Any]) -> str:
    """Which controller file the scorecard notebook scored, in words."""
    given = (info.get("parameters") or {}).get("spec_path") or ""
    return (f"spec_path {given}" if given else
            "the default spec, results/design_case8.json of the design notebook")


def _beyond_view(build: Path, expected: Path, beyond: Mapping[str, Any], root: str
                 ) -> dict[str, Any]:
    """The section beyond the paper: the cards as tables, the figure, the scorecard
    notebook's targets (as lists, one per artefact)."""
    printed = _printed_values(expected / f"{SCORECARD}.csv")
    cells = []
    for row in beyond["comparisons"][SCORECARD]:
        e = row.expected
        cell = Cell(SCORECARD, row, printed[e.key], root=root, sig=True)
        cell.anchor = "row-" + _slug(f"{SCORECARD} {e.artefact} {e.case} {e.quantity}")
        cells.append(cell)
    rest: dict[str, list[Cell]] = {}
    for c in sorted(cells, key=lambda c: c.expected.unit == "verdict"):  # values, then verdicts
        rest.setdefault(c.expected.artefact, []).append(c)
    cards = beyond["cards"]
    controller = list(cards)[-1]
    fig = FigureFile(SCORECARD_CARDS,
                     "One marker per controller, Cases 1-7 in the paper's colours (the shaped "
                     "Cases 6 and 7 hollow), the controller scored beside them a diamond: "
                     "ω<sub>b</sub>, PM, GM, ω<sub>c</sub>, the |S<sub>er,1</sub>| peak, the "
                     "80-160 Hz pseudo-sensitivity peak, and the worst PM and GM over the plant "
                     "variations, with the paper's bounds dashed; the last panel divides each "
                     "controller's Table VII errors by Case 1's.",
                     "the scorecard")
    info = beyond["notebooks"][SCORECARD]
    tables = _score_tables(cards)
    for t in tables:  # the calibration every card shares, said once under Table VII
        t["after"] = _score_common(cards) if t["title"].startswith("Table VII") else ""
    return {"anchor": BEYOND_ANCHOR, "title": BEYOND_TITLE, "controller": controller,
            "spec": _beyond_spec(info), "quick": bool(info.get("quick")),
            "tables": tables,
            "figure": _figure_view(fig, build, [SCORECARD]),
            "figure_art": {"anchor": "scorecard-figure", "label": "The scorecard"},
            "rest": [{"caption": _BEYOND_CAPTIONS.get(a, a), "cells": cs}
                     for a, cs in rest.items()],
            "counts": _counts(cells), "summary": Summary.of(beyond["comparisons"][SCORECARD]),
            "failures": [c for c in cells if c.failed],
            "notebooks": list(BEYOND_STEMS)}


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
        printed = _printed_values(expected / f"{stem}.csv")
        for row in comparisons[stem]:
            e = row.expected
            cell = Cell(stem, row, printed[e.key], root=root)
            cell.anchor = "row-" + _slug(f"{stem} {e.artefact} {e.case} {e.quantity}")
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
                grids.append(_grid_view(art, grid, pool, used, i))
            extra = [c for (s, a, _, _), c in cells.items()
                     if a == art.label and any(s in g.stems for g in art.grids)
                     and c.key not in used]
            used.update(c.key for c in extra)
            figures = [_figure_view(f, build, stems) for f in art.figures
                       if _stem_of_figure(f.name, stems)]
            members = [c for g in grids for _, line in g.body for c in line if c] + extra
            notebook_stems = sorted({c.stem for c in members} | {f["stem"] for f in figures},
                                    key=stems.index)
            arts.append({"artefact": art, "grids": grids, "extra": extra, "figures": figures,
                         "counts": _counts(members), "notebooks": notebook_stems})
        text_rows = [c for (_, a, _, _), c in cells.items()
                     if a == f"Sec. {sec.key}" and c.key not in used]
        used.update(c.key for c in text_rows)
        sections.append({"section": sec, "artefacts": arts, "text_rows": text_rows,
                         "claims": []})
    by_key = {s["section"].key: s for s in sections}
    for stem in stems:
        for c in by_stem[stem]:
            if c.expected.artefact == "claim" and c.key not in used:
                c.statement, c.why = _statement(c.expected.source)
                by_key[_section_of(c.expected.source)]["claims"].append(c)
                used.add(c.key)
    for s in sections:
        s["claim_counts"] = _counts(s["claims"])
        s["counts"] = _counts([c for a in s["artefacts"] for g in a["grids"]
                               for _, line in g.body for c in line if c]
                              + [c for a in s["artefacts"] for c in a["extra"]]
                              + s["text_rows"] + s["claims"])
    other = [c for stem in stems for c in by_stem[stem] if c.key not in used]
    other_figures = [_figure_view(FigureFile(name, ""), build, stems)
                     for name in _other_figures(build, stems)]
    sections = [s for s in sections if s["artefacts"] or s["claims"] or s["text_rows"]]

    summary = sum((Summary.of(comparisons[s]) for s in stems), Summary())
    per_stem = [{"stem": s, "summary": Summary.of(comparisons[s]).line(every_kind=False),
                 "html": f"notebooks/{s}.html", **notebooks[s]} for s in stems]
    total_time = sum(n["duration"] or 0.0 for n in notebooks.values())
    failures = [c for s in stems for c in by_stem[s] if c.failed]
    modes = {n["quick"] for n in notebooks.values()}
    beyond_view, beyond_stems, beyond_time = None, [], None
    if beyond is not None:
        beyond_view = _beyond_view(build, expected, beyond, root)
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
        summary=summary, tallies=_tallies(summary), failures=failures, sections=sections,
        other=other, other_figures=other_figures, per_stem=per_stem, total_time=total_time,
        beyond=beyond_view, beyond_stems=beyond_stems, beyond_time=beyond_time,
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
                where[1][stem] = _notebook_info(build / "notebooks" / f"{stem}.ipynb")
            except (OSError, ValueError) as exc:
                problems.append(f"{stem}: {exc}")
        try:
            beyond["cards"] = _read_cards(build / "results" / f"{SCORECARD_CARDS}.csv")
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
        for name in [*_figure_names(), *_other_figures(build, stems), SCORECARD_CARDS]:
            for ext in ("png", "pdf"):
                src = build / "figures" / f"{name}.{ext}"
                if src.is_file():
                    shutil.copyfile(src, partial / "figures" / src.name)
        exporter = _exporter()
        for stem in stems:
            art = next((a.anchor for a in ARTEFACTS
                        if any(stem in g.stems for g in a.grids)
                        or any(_stem_of_figure(f.name, stems) == stem for f in a.figures)), "")
            _export_notebook(exporter, build / "notebooks" / f"{stem}.ipynb",
                             partial / "notebooks" / f"{stem}.html",
                             f"../index.html#{art}" if art else "../index.html",
                             f"{stem}: executed notebook")
        for stem in BEYOND_STEMS:
            _export_notebook(exporter, build / "notebooks" / f"{stem}.ipynb",
                             partial / "notebooks" / f"{stem}.html",
                             f"../index.html#{BEYOND_ANCHOR}",
                             f"{stem}: executed notebook (beyond the paper)")
        (partial / "index.html").write_text(html, encoding="utf-8")
        # swap in the new folders, then the page (each a rename; other files, such as the
        # tests' screenshot.png, stay)
        for name in ("figures", "notebooks"):
            if (out / name).exists():
                (out / name).rename(previous / name)
            (partial / name).rename(out / name)
        (partial / "index.html").replace(out / "index.html")
    finally:
        shutil.rmtree(partial, ignore_errors=True)
        shutil.rmtree(previous, ignore_errors=True)
    return out / "index.html"


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: write the reproduction report; 1 (naming each problem) if an input is missing.

    Parameters
    ----------
    argv : sequence of str, optional
        ``[--build DIR] [--out DIR] [--expected DIR]``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0 if the report was written, 1 otherwise.

    Raises
    ------
    SystemExit
        With status 2 for arguments argparse refuses, and 0 for ``--help``.
    """
    import argparse

    p = argparse.ArgumentParser(prog="python -m resetlab.paper.report",
                                description=main.__doc__.splitlines()[0])
    p.add_argument("--build", default=None,
                   help="build directory holding results/, notebooks/ and figures/ "
                        "(default: build/ of the checkout)")
    p.add_argument("--out", default=None, help="output folder (default: BUILD/report)")
    p.add_argument("--expected", default=None,
                   help="folder of the paper's values (default: expected/ of the checkout)")
    args = p.parse_args(argv)
    try:
        index = build_report(args.build, args.out, args.expected)
    except ReportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {index}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
