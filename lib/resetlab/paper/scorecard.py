"""A scorecard of one controller on the calibrated stage, to set beside the paper's seven cases.

:func:`score` measures one loop (any :class:`~resetlab.loop.DualLoop` or
:class:`~resetlab.loop.ResetLoop`, on its own plant: the calibrated P-621.1CD model for the
paper's cases) with the recipes of :mod:`resetlab.paper.measures`, the ones the notebooks
call, with their default settings, so that the card of a paper case holds the notebooks'
numbers for it:

- **omega_b, PM, GM** and **omega_c**: :func:`~resetlab.paper.measures.margins` and
  :func:`~resetlab.paper.measures.bandwidth` (the ``open_loop`` and ``closed_loop``
  notebooks).
- **peak |S_er,1| and peak pseudo-sensitivity**, and in **80-160 Hz** the pseudo-sensitivity's
  peak, its log-frequency mean, its largest excess over paper Case 1 on the same plant and
  the share of the band above it: :func:`~resetlab.paper.measures.pseudo_sensitivity` and
  :func:`~resetlab.paper.measures.band_measures` (``sensitivity``).
- **resets per period, 20-300 Hz**, simulated and predicted, the band of the scan where
  each exceeds 2 and the share where they agree: :func:`~resetlab.paper.measures.resets_scan`
  (``multiple_reset``).
- **Table VII**: the RMS of ``e = r - y_m`` of triangles at its nine frequencies on the
  tracking notebook's default virtual stage (:func:`tracking_stage`: the recorded
  :mod:`resetlab.paper.virtual_stage`, the actuator's hysteresis and white sensor noise).

``quick`` shrinks what the notebooks' ``quick`` shrinks (the sensitivity grid and the resets
scan; the margin, bandwidth and tracking runs are the same) and the robustness grid
(3 x 3 x 3 plants instead of 5 x 5 x 5).

**Robustness.** The controller is kept fixed, as a real controller is, and the plant varied:
first flexible resonance +-10 %, delay +-20 %, gain +-20 %, a 5 x 5 x 5 grid (125 plants, the
nominal one its centre) built with :meth:`ModalPlant.with_parameters`. In particular the NRC
damping gain, which the paper sets from the plant's DC gain (``gamma/|G(0)|``), is *not*
recomputed for each variant: each variant's loop is the same blocks around the varied plant
(``DualLoop(varied, loop.damping, loop.tracking, loop.reset, loop.shaping)``). Each variant's
base-linear closed loop is checked first (:meth:`ResetLoop.check_stable`); an unstable
variant has no meaningful PM or GM, so it is counted (``n_unstable``) and left out of the
worst PM, GM and predicted resets, which are taken over the stable variants. The variants go
through the ``map`` argument (``map(function, plants)``; default the builtin, serial), so a
distributed map plugs in, e.g. ``lambda f, xs: sweep(f, xs, client=client)``.

:func:`scorecard_table`, :func:`write_scorecards_csv` and
:func:`resetlab.paper.figures.scorecard_figure` put several cards side by side.

**Command line.** ``python -m resetlab.paper.scorecard SPEC.json [...] [--out DIR]
[--workers N | --scheduler ADDRESS] [--quick]`` scores each controller file
(:mod:`resetlab.paper.spec`) beside the paper's Cases 1-7 on the calibrated stage, prints the
side-by-side table and writes ``<DIR>/results/scorecard_cards.csv`` and
``<DIR>/figures/scorecard_cards.png`` (and ``.pdf``); ``DIR`` defaults to
``build/runs/scorecard``. The plant variations of every card run through one Dask client
(:func:`resetlab.sweep.sweep`): a local cluster of ``--workers`` workers, or the scheduler at
``--scheduler``; ``--workers 1`` (the default) runs them in this process.

**The scorecard notebook** (``notebooks/scorecard.ipynb``) does the same for one controller
file (:func:`resolve_spec`: by default Case 8, :data:`DEFAULT_SPEC` of the ``design``
notebook in the same output folder), writing the same two files, and checks the design's
constraints on its card (:func:`constraint_rows`) and, for the default controller,
:func:`default_spec_rows` (Case 8's card against the ``design`` notebook's results).
``results/scorecard.csv`` is that notebook's results file (the stem's), not the cards.
"""

from __future__ import annotations

import builtins
import csv
import functools
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np
from numpy.typing import NDArray

from .._files import atomic_open
from .._validate import describe
from ..loop import DualLoop, ResetLoop, UnstableLoopError
from ..plant import ModalPlant
from ..sim import DiscreteLoop, discretise
from ..sweep import plant_grid
from ..units import mag_to_db, rad_to_deg, rad_to_hz
from ._formats import format_card_value
from .cases import SAMPLE_TIME, paper_case, paper_spec
from .constraints import GM_MIN_DB, PM_MIN_DEG, S_PEAK_MAX_DB
from .measures import (
    BAND_HZ,
    N_HARMONICS,
    SCAN_GRID,
    band_measures,
    bandwidth,
    margins,
    pseudo_sensitivity,
    resets_scan,
)
from .results import read_results, result
from .spec import SpecError, load_spec
from .virtual_stage import DEFAULT_MODEL, TABLE_VII_HZ, VirtualStage, load_virtual_stage

__all__ = [
    "TABLE_VII_HZ",
    "VARIATION",
    "ScorecardRow",
    "VariantScore",
    "Robustness",
    "Scorecard",
    "score",
    "robustness",
    "tracking_stage",
    "scorecard_table",
    "write_scorecards_csv",
    "check_cards",
    "PAPER_CASES",
    "check_cases",
    "score_beside_cases",
    "DEFAULT_SPEC",
    "DEFAULT_SPEC_ARTEFACT",
    "resolve_spec",
    "constraint_rows",
    "default_spec_rows",
]

# -- the robustness grid ----------------------------------------------------------------------
#: Relative half-ranges of the plant variations: first resonance, delay, gain.
VARIATION = {"resonance": 0.10, "delay": 0.20, "gain": 0.20}
GRID_POINTS = (5, 3)  # points per varied parameter: full, quick


# -- results ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ScorecardRow:
    """One tidy row of a scorecard.

    Attributes
    ----------
    quantity : str
        What the row measures (``omega_b``, ``rms_error_at_100hz``, ...).
    value : float
        Its value, in ``unit``.
    unit : str
        ``Hz``, ``deg``, ``dB``, ``um``, or ``1`` for a count or share.
    note : str
        How it was measured, or where.
    """

    quantity: str
    value: float
    unit: str
    note: str = ""


@dataclass(frozen=True)
class VariantScore:
    """The robustness measures of one plant variant (what ``map`` returns for each plant).

    Attributes
    ----------
    stable : bool
        The base-linear closed loop is stable.
    omega_b_hz, pm_deg, gm_db : float
        Crossover [Hz], phase margin [deg], gain margin [dB]; nan when unstable.
    max_predicted_resets : float
        Largest predicted resets per period over 20-300 Hz [-]; nan when unstable.
    error : str
        Why the margins could not be found (e.g. no 0 dB crossing on the grid), or "".
    """

    stable: bool
    omega_b_hz: float
    pm_deg: float
    gm_db: float
    max_predicted_resets: float
    error: str = ""

    @property
    def evaluated(self) -> bool:
        """Stable, and its margins found."""
        return self.stable and not self.error


@dataclass(frozen=True)
class Robustness:
    """The controller's measures over plant variations, and their worst values.

    Attributes
    ----------
    scales : tuple
        Per plant, its ``(resonance, delay, gain)`` scale factors [-] (None for plants
        given by the caller).
    variants : tuple of VariantScore
        Per plant, in the same order.
    """

    scales: tuple[tuple[float, float, float] | None, ...]
    variants: tuple[VariantScore, ...]

    @property
    def n_plants(self) -> int:
        """Number of plants evaluated."""
        return len(self.variants)

    @property
    def n_unstable(self) -> int:
        """Variants whose base-linear closed loop is unstable (left out of the worst values)."""
        return sum(not v.stable for v in self.variants)

    @property
    def n_failed(self) -> int:
        """Stable variants whose margins could not be found (left out of the worst values)."""
        return sum(v.stable and bool(v.error) for v in self.variants)

    def worst(self, field: str) -> tuple[float, int | None]:
        """``(worst value, index of its plant)`` of ``field`` over the evaluated variants.

        Parameters
        ----------
        field : str
            ``"pm_deg"`` or ``"gm_db"`` (worst: smallest) or ``"max_predicted_resets"``
            (worst: largest).

        Returns
        -------
        tuple
            ``(nan, None)`` when no variant was evaluated.

        Raises
        ------
        ValueError
            If ``field`` is not one of the three.
        """
        pick = {"pm_deg": min, "gm_db": min, "max_predicted_resets": max}.get(field)
        if pick is None:
            raise ValueError(f"field must be 'pm_deg', 'gm_db' or 'max_predicted_resets'; "
                             f"got {field!r}")
        ok = [i for i, v in enumerate(self.variants) if v.evaluated]
        if not ok:
            return float("nan"), None
        i = pick(ok, key=lambda j: getattr(self.variants[j], field))
        return float(getattr(self.variants[i], field)), i

    def label(self, index: int | None) -> str:
        """How plant ``index`` varies the nominal one, in words.

        Parameters
        ----------
        index : int or None
            The plant's index in ``variants`` (None: no plant).

        Returns
        -------
        str
            ``"resonance x0.9, delay x1.2, gain x1.2"`` for a grid plant, ``"plant 3"`` for a
            plant given by the caller, ``""`` for None.
        """
        if index is None or self.scales[index] is None:
            return "" if index is None else f"plant {index}"
        r, d, g = self.scales[index]
        return f"resonance x{r:.3g}, delay x{d:.3g}, gain x{g:.3g}"


@dataclass(frozen=True)
class Scorecard:
    """One controller's measures on its plant, in the notebooks' definitions (module docstring).

    Attributes
    ----------
    omega_b_hz, pm_deg, gm_db : float
        Open-loop crossover [Hz], phase margin [deg], gain margin [dB] of ``L_1``.
    omega_c_hz : float
        Closed-loop bandwidth [Hz]: ``|T_yr,1|`` leaves +-3 dB.
    peak_s_er1_db, peak_pseudo_db : float
        Peaks of ``|S_er,1|`` and of the pseudo-sensitivity [dB].
    band_peak_db, band_mean_db : float
        Peak and log-frequency mean of the pseudo-sensitivity in 80-160 Hz [dB].
    band_excess_db, band_share_above : float
        Its largest excess over paper Case 1 on the same plant there [dB], and the share of
        the band where it is above Case 1 [-] (nan without a Case 1 on the plant).
    predicted_resets_max, simulated_resets_max : float
        Largest resets per period over 20-300 Hz, predicted and simulated [-].
    predicted_resets_band_hz, simulated_resets_band_hz : tuple of float or None
        ``(lowest, highest)`` scan frequency [Hz] with more than two, or None.
    resets_share_agreeing : float
        Share of the scan where the two counts agree [-] (nan for a linear loop).
    rms_um : tuple of float
        Table VII RMS errors at :data:`TABLE_VII_HZ` [um].
    triangle_amplitude_um, noise_std_um : float
        The calibrated triangle amplitude and sensor noise used [um].
    hysteresis_width_ratio : float
        The virtual stage's hysteresis width ratio (0 on the linear stage) [-].
    robustness : Robustness or None
        Over plant variations; None when not asked for.
    linear : bool
        The loop has no reset element.
    quick : bool
        Scored with the quick grids.
    """

    omega_b_hz: float
    pm_deg: float
    gm_db: float
    omega_c_hz: float
    peak_s_er1_db: float
    peak_pseudo_db: float
    band_peak_db: float
    band_mean_db: float
    band_excess_db: float
    band_share_above: float
    predicted_resets_max: float
    predicted_resets_band_hz: tuple[float, float] | None
    simulated_resets_max: float
    simulated_resets_band_hz: tuple[float, float] | None
    resets_share_agreeing: float
    rms_um: tuple[float, ...]
    triangle_amplitude_um: float
    noise_std_um: float
    hysteresis_width_ratio: float
    robustness: Robustness | None
    linear: bool
    quick: bool

    def rows(self) -> list[ScorecardRow]:
        """The card as tidy rows (quantity, value, unit, note), in a fixed order.

        Returns
        -------
        list of ScorecardRow
            Quantities named as in the notebooks' results where they have one
            (``omega_b``, ``pm``, ``gm``, ``omega_c``, ``max_simulated_resets_per_period``,
            ``rms_error_at_100hz``, ...).

        Examples
        --------
        >>> from resetlab.paper import paper_case
        >>> from resetlab.paper.scorecard import score
        >>> card = score(paper_case(7), quick=True, robustness=False)
        >>> [(r.quantity, round(r.value, 1), r.unit) for r in card.rows()[:4]]
        [('omega_b', 305.9, 'Hz'), ('pm', 66.1, 'deg'), ('gm', 6.6, 'dB'), ('omega_c', 840.2, 'Hz')]
        """
        band = f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz"
        rows = [ScorecardRow("omega_b", self.omega_b_hz, "Hz", "first 0 dB crossing of L_1"),
                ScorecardRow("pm", self.pm_deg, "deg"),
                ScorecardRow("gm", self.gm_db, "dB"),
                ScorecardRow("omega_c", self.omega_c_hz, "Hz", "|T_yr,1| leaves +-3 dB"),
                ScorecardRow("peak_s_er1", self.peak_s_er1_db, "dB", "max |S_er,1|"),
                ScorecardRow("peak_pseudo_sensitivity", self.peak_pseudo_db, "dB",
                             f"harmonics up to {N_HARMONICS} (the 6 dB peak)"),
                ScorecardRow("band_peak_pseudo_sensitivity", self.band_peak_db, "dB", band),
                ScorecardRow("band_mean_pseudo_sensitivity", self.band_mean_db, "dB",
                             f"{band}, mean of dB on a log-frequency axis"),
                ScorecardRow("band_excess_over_case1", self.band_excess_db, "dB",
                             f"{band}, largest dB difference to paper Case 1 on the same plant"),
                ScorecardRow("band_share_above_case1", self.band_share_above, "1",
                             f"{band}, share on a log-frequency axis")]
        rows += self._reset_rows() + self._tracking_rows() + self._robust_rows()
        return rows

    def _reset_rows(self) -> list[ScorecardRow]:
        rows, scan = [], f"{SCAN_GRID.f_min_hz:g}-{SCAN_GRID.f_max_hz:g}"
        for kind, top, band in (("predicted", self.predicted_resets_max,
                                 self.predicted_resets_band_hz),
                                ("simulated", self.simulated_resets_max,
                                 self.simulated_resets_band_hz)):
            lo, hi = band if band is not None else (math.nan, math.nan)
            note = "none" if band is None else f"{lo:.0f}-{hi:.0f} Hz"
            rows += [ScorecardRow(f"max_{kind}_resets_per_period", top, "1",
                                  f"{scan} Hz; more than 2 at {note}"),
                     ScorecardRow(f"{kind}_multiple_resets_from", lo, "Hz", "nan: none"),
                     ScorecardRow(f"{kind}_multiple_resets_to", hi, "Hz", "nan: none")]
        rows.append(ScorecardRow("share_agreeing", self.resets_share_agreeing, "1",
                                 "linear loop: no resets" if self.linear else
                                 "share of the scan where the counts agree"))
        return rows

    def _tracking_rows(self) -> list[ScorecardRow]:
        rows = [ScorecardRow(f"rms_error_at_{f:g}hz", v, "um", "Table VII triangle")
                for f, v in zip(TABLE_VII_HZ, self.rms_um, strict=True)]
        return rows + [
            ScorecardRow("triangle_amplitude", self.triangle_amplitude_um, "um",
                         "calibrated on paper Case 1 (same for every controller)"),
            ScorecardRow("noise_std", self.noise_std_um, "um",
                         "calibrated on paper Case 1 (same for every controller)"),
            ScorecardRow("hysteresis_width_ratio", self.hysteresis_width_ratio, "1",
                         "the virtual stage's actuator hysteresis, calibrated on paper Case 1 "
                         "(same for every controller)")]

    def _robust_rows(self) -> list[ScorecardRow]:
        r = self.robustness
        if r is None:
            return []
        kept = r.n_plants - r.n_unstable - r.n_failed
        excluded = (f"over the {kept} stable variants ({r.n_unstable} unstable and "
                    f"{r.n_failed} without margins left out)")
        grid = ("plants given by the caller" if all(s is None for s in r.scales) else
                "first resonance +-10 %, delay +-20 %, gain +-20 %")
        rows = [ScorecardRow("robust_n_plants", float(r.n_plants), "1",
                             f"{grid}; the controller fixed (NRC gain kept from the nominal "
                             "plant's DC gain)"),
                ScorecardRow("robust_n_unstable", float(r.n_unstable), "1",
                             "base-linear closed loop unstable: PM, GM meaningless, left out "
                             "of the worst values")]
        for q, field, unit in (("robust_worst_pm", "pm_deg", "deg"),
                               ("robust_worst_gm", "gm_db", "dB"),
                               ("robust_worst_predicted_resets_per_period",
                                "max_predicted_resets", "1")):
            value, i = r.worst(field)
            ties = sum(v.evaluated and getattr(v, field) == value for v in r.variants)
            at = ("no stable variant" if i is None else r.label(i) if ties <= 1
                  else f"{ties} variants, e.g. {r.label(i)}")
            rows.append(ScorecardRow(q, value, unit, f"at {at}; {excluded}"))
        return rows


# -- the scoring ----------------------------------------------------------------------------------
def score(loop: ResetLoop, *, plant=None, quick: bool = False, robustness=None,
          map: Callable = builtins.map) -> Scorecard:
    """The scorecard of one controller on its plant (definitions in the module docstring).

    Parameters
    ----------
    loop : ResetLoop
        The controller with its plant: any :class:`~resetlab.loop.ResetLoop` (a
        :class:`~resetlab.loop.DualLoop` included) whose blocks the simulator can
        discretise.
    plant : optional
        Score the same controller blocks around this plant instead of ``loop.plant``.
    quick : bool
        The notebooks' quick grids (sensitivity 250 points, resets scan 12) and a 3 x 3 x 3
        robustness grid.
    robustness : None, bool, int or sequence of plants
        None or True: the default grid (5 points per parameter, 3 when ``quick``); an int
        ``n >= 1``: ``n`` points per parameter (odd ``n`` includes the nominal plant); a
        non-empty sequence of plants: those; False: no robustness.
    map : callable
        ``map(function, plants)`` returning an iterable of the function's results in order
        (default the builtin ``map``, serial); used for the plant variants only.

    Returns
    -------
    Scorecard

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop, ``quick`` is not a bool, ``map`` is not callable,
        ``robustness`` is of another type, or a grid is asked for a plant that is not a
        :class:`~resetlab.plant.ModalPlant`.
    ValueError
        If the loop's base-linear closed loop is unstable (:class:`UnstableLoopError`),
        ``robustness`` is an int < 1 or an empty sequence, or ``map`` returns another
        number of results than plants.

    Examples
    --------
    Paper Case 7, quick and without robustness:

    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.scorecard import score
    >>> card = score(paper_case(7), quick=True, robustness=False)
    >>> round(card.omega_b_hz, 1), round(card.pm_deg, 1), round(card.omega_c_hz, 1)
    (305.9, 66.1, 840.2)
    >>> card.simulated_resets_max, card.predicted_resets_max
    (2.0, 2.0)
    >>> round(card.rms_um[5], 4)  # 100 Hz
    0.0292
    """
    if not isinstance(quick, bool):
        raise TypeError(f"quick must be a bool; got {describe(quick)}")
    if not callable(map):
        raise TypeError(f"map must be a callable map(function, items); got {describe(map)}")
    loop = _nominal(loop, plant)
    plants, scales = _variant_plants(loop.plant, robustness, quick)
    stage = tracking_stage()
    fields = {**_margin_fields(loop), **_sensitivity_fields(loop, quick)}
    dl = discretise(loop, SAMPLE_TIME)  # one discretisation for the scan and Table VII
    scan, reset_fields = _reset_fields(loop, dl, quick)
    fields.update(reset_fields)
    fields["rms_um"] = _table_vii(dl, stage)
    robust = (None if plants is None else
              _robustness(loop, plants, scales, scan, map))
    return Scorecard(**fields, triangle_amplitude_um=stage.amplitude,
                     noise_std_um=stage.noise_std, hysteresis_width_ratio=stage.width_ratio,
                     robustness=robust, linear=loop.reset is None, quick=quick)


def _rebuild(loop: ResetLoop, plant) -> ResetLoop:
    """The same controller blocks around ``plant`` (nothing retuned; stability not checked)."""
    if isinstance(loop, DualLoop):
        return DualLoop(plant, loop.damping, loop.tracking, loop.reset, loop.shaping,
                        check_stability=False)
    return ResetLoop(plant, loop.reset, c_pre=loop.c_pre, c_par=loop.c_par, c_pos=loop.c_pos,
                     shaping=loop.shaping, damping=loop.damping, check_stability=False)


def _nominal(loop: object, plant) -> ResetLoop:
    if not isinstance(loop, ResetLoop):
        raise TypeError(f"loop must be a ResetLoop (DualLoop included); got {describe(loop)}")
    if plant is not None:
        loop = _rebuild(loop, plant)
    try:
        loop.check_stable()
    except UnstableLoopError as exc:
        raise UnstableLoopError(f"loop: cannot score an unstable loop ({exc})") from None
    return loop


def _margin_fields(loop: ResetLoop) -> dict:
    """omega_b, PM, GM and omega_c (:func:`~resetlab.paper.measures.margins` and
    :func:`~resetlab.paper.measures.bandwidth`)."""
    m = margins(loop)
    return {"omega_b_hz": float(rad_to_hz(m.omega_b)),
            "pm_deg": float(rad_to_deg(m.phase_margin)),
            "gm_db": float(mag_to_db(m.gain_margin)),
            "omega_c_hz": float(rad_to_hz(bandwidth(loop)))}


def _sensitivity_fields(loop: ResetLoop, quick: bool) -> dict:
    """Peaks and the 80-160 Hz band (:func:`~resetlab.paper.measures.pseudo_sensitivity`,
    :func:`~resetlab.paper.measures.band_measures` against paper Case 1 on the same plant)."""
    f_hz, ps = pseudo_sensitivity(loop, quick=quick)
    b = band_measures(f_hz, ps.magnitude, _case1_magnitude(loop.plant, quick))
    return {"peak_s_er1_db": float(mag_to_db(np.max(np.abs(ps.S[0])))),
            "peak_pseudo_db": float(mag_to_db(np.max(ps.magnitude))),
            "band_peak_db": b.peak_db, "band_mean_db": b.mean_db,
            "band_excess_db": b.excess_db, "band_share_above": b.share_above}


def _case1_magnitude(plant, quick: bool) -> NDArray | None:
    """Paper Case 1's pseudo-sensitivity magnitude on ``plant`` (None where Case 1 cannot be
    built there: no DC gain for the NRC, or unstable)."""
    try:
        base = paper_case(1, plant)
    except (TypeError, ValueError):
        return None
    return pseudo_sensitivity(base, quick=quick)[1].magnitude


def _reset_fields(loop: ResetLoop, dl: DiscreteLoop, quick: bool) -> tuple[NDArray, dict]:
    """Resets per period over 20-300 Hz, simulated (on ``dl``, the loop discretised) and
    predicted (:func:`~resetlab.paper.measures.resets_scan`)."""
    (scan,) = resets_scan([loop], [dl], quick=quick)
    return scan.measured.omega, {
        "predicted_resets_max": float(scan.predicted.max()),
        "predicted_resets_band_hz": scan.predicted_band_hz,
        "simulated_resets_max": float(scan.simulated.max()),
        "simulated_resets_band_hz": scan.simulated_band_hz,
        "resets_share_agreeing": scan.share_agreeing}


def _table_vii(dl: DiscreteLoop, stage: VirtualStage) -> tuple[float, ...]:
    """Table VII of the discretised loop ``dl`` on ``stage``
    (:meth:`~resetlab.paper.virtual_stage.VirtualStage.table`)."""
    return tuple(float(v) for v in stage.table({0: dl})[0])


def tracking_stage(model: str = DEFAULT_MODEL) -> VirtualStage:
    """The virtual stage every card's Table VII is measured on: the tracking notebook's.

    The recorded :func:`resetlab.paper.virtual_stage.load_virtual_stage` of ``model`` (default
    the hysteresis stage): the triangle amplitude, the actuator's hysteresis and the sensor
    noise calibrated on paper Case 1, which the tracking notebook recomputes and checks. They
    describe the paper's experiment, not a controller: every card uses them, whatever its loop
    or plant (package data: no checkout needed).

    Parameters
    ----------
    model : str
        ``"hysteresis"`` (default) or ``"linear"``.

    Returns
    -------
    resetlab.paper.virtual_stage.VirtualStage

    Examples
    --------
    >>> from resetlab.paper.scorecard import tracking_stage
    >>> st = tracking_stage()
    >>> st.model, round(1e3 * st.amplitude, 1), round(1e3 * st.noise_std, 2)  # [nm]
    ('hysteresis', 119.2, 0.83)
    """
    return load_virtual_stage(model)


# -- robustness -----------------------------------------------------------------------------------
def _plant_grid(plant: ModalPlant, n: int, spans: Mapping[str, float] = VARIATION
                ) -> tuple[list[tuple[float, float, float]], list[ModalPlant]]:
    """``n`` x ``n`` x ``n`` variants of ``plant`` (:func:`resetlab.sweep.plant_grid`): first
    flexible resonance, delay and gain scaled by ``1 - span`` ... ``1 + span`` (for odd ``n``
    the centre exactly 1: the nominal plant), with each variant's three factors."""
    if not isinstance(plant, ModalPlant):
        raise TypeError(f"robustness: a plant grid needs a ModalPlant (with_parameters); the "
                        f"plant is {describe(plant)}: pass robustness=False or a sequence "
                        "of plants")
    if not any(not m.rigid for m in plant.modes):
        raise ValueError("robustness: the plant has no flexible mode to vary")
    def span(key):  # n = 1: the nominal plant alone
        return (1.0 - spans[key], 1.0 + spans[key], n) if n > 1 else (1.0, 1.0, 1)

    plants = plant_grid(plant, first_mode=span("resonance"), delay=span("delay"),
                        gain=span("gain"))
    keys = ("first_mode", "delay", "gain")
    scales = [tuple(float(p.provenance["variation"][k]) for k in keys) for p in plants]
    return scales, plants


def _variant_plants(plant, robustness, quick: bool) -> tuple[list | None, list | None]:
    """The plants to vary over (and their scales), from the ``robustness`` argument."""
    if robustness is False:
        return None, None
    if robustness is None or robustness is True:
        robustness = GRID_POINTS[1] if quick else GRID_POINTS[0]
    if isinstance(robustness, numbers.Integral):
        if robustness < 1:
            raise ValueError(f"robustness must be an int >= 1 (points per parameter); "
                             f"got {robustness!r}")
        scales, plants = _plant_grid(plant, int(robustness))
        return plants, scales
    if isinstance(robustness, Sequence) and not isinstance(robustness, str):
        plants = list(robustness)
        if not plants:
            raise ValueError("robustness must be a non-empty sequence of plants; got an "
                             "empty one")
        bad = [i for i, p in enumerate(plants) if not (isinstance(p, ct.LTI) or callable(p))]
        if bad:
            raise TypeError(f"robustness[{bad[0]}] must be a plant; got "
                            f"{describe(plants[bad[0]])}")
        return plants, [None] * len(plants)
    raise TypeError(f"robustness must be None, a bool, an int or a sequence of plants; "
                    f"got {describe(robustness)}")


def _score_variant(plant, *, loop: ResetLoop, omega_resets: NDArray | None) -> VariantScore:
    """The robustness measures of the controller of ``loop`` around ``plant`` (picklable:
    module level, used through :func:`functools.partial`); without ``omega_resets`` no
    resets are predicted (``max_predicted_resets`` nan)."""
    varied = _rebuild(loop, plant)
    try:
        varied.check_stable()
    except UnstableLoopError:
        return VariantScore(False, math.nan, math.nan, math.nan, math.nan)
    try:
        m = margins(varied)
    except ValueError as exc:  # e.g. no 0 dB crossing on the grid
        return VariantScore(True, math.nan, math.nan, math.nan, math.nan, str(exc))
    resets = (math.nan if omega_resets is None else
              float(varied.pseudo_sensitivity(omega_resets, N_HARMONICS).resets_per_period.max()))
    return VariantScore(True, float(rad_to_hz(m.omega_b)), float(rad_to_deg(m.phase_margin)),
                        float(mag_to_db(m.gain_margin)), resets)


def robustness(loop: ResetLoop, points: int = GRID_POINTS[0], *,
               omega_resets: NDArray | None = None,
               map: Callable = builtins.map) -> Robustness:  # noqa: A002
    """The controller of ``loop`` kept fixed, its plant varied: the scorecard's robustness.

    The plant grid of the module docstring (first flexible resonance +-10 %, delay +-20 %,
    gain +-20 %, ``points`` per parameter) around ``loop.plant``; each variant's base-linear
    stability, its omega_b, PM and GM (:func:`~resetlab.paper.measures.margins`), and, on
    ``omega_resets``, its largest predicted resets per period.

    Parameters
    ----------
    loop : ResetLoop
        The controller with its nominal plant, a :class:`~resetlab.plant.ModalPlant`.
    points : int
        Points per varied parameter, >= 1 (default 5; the scorecard's quick grid is 3; odd
        ``points`` include the nominal plant).
    omega_resets : array_like, optional
        Frequencies [rad/s] of the resets prediction; default none (no resets predicted).
    map : callable
        ``map(function, plants)`` returning the function's results in order (default the
        builtin, serial).

    Returns
    -------
    Robustness

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop or its plant not a ModalPlant, or ``map`` returns
        something else than the function's results.
    ValueError
        If ``points`` < 1, the plant has no flexible mode, or ``map`` returns another
        number of results than plants.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.scorecard import robustness
    >>> r = robustness(paper_case(7), 3)
    >>> r.n_plants, r.n_unstable, round(r.worst("gm_db")[0], 2)
    (27, 0, 4.38)
    >>> r.label(r.worst("gm_db")[1])
    'resonance x1.1, delay x1.2, gain x1.2'
    """
    if not isinstance(loop, ResetLoop):
        raise TypeError(f"loop must be a ResetLoop (DualLoop included); got {describe(loop)}")
    if not callable(map):
        raise TypeError(f"map must be a callable map(function, items); got {describe(map)}")
    plants, scales = _variant_plants(loop.plant, _points(points), False)
    omega = None if omega_resets is None else np.asarray(omega_resets, dtype=float)
    return _robustness(loop, plants, scales, omega, map)


def _points(points: object) -> int:
    if isinstance(points, bool) or not isinstance(points, numbers.Integral) or points < 1:
        raise ValueError(f"points must be an int >= 1 (points per varied parameter); got "
                         f"{points!r}")
    return int(points)


def _robustness(loop: ResetLoop, plants: list, scales: list, omega_resets: NDArray | None,
                map: Callable) -> Robustness:
    f = functools.partial(_score_variant, loop=loop, omega_resets=omega_resets)
    out = list(map(f, plants))
    if len(out) != len(plants):
        raise ValueError(f"map returned {len(out)} results for {len(plants)} plants")
    bad = [i for i, v in enumerate(out) if not isinstance(v, VariantScore)]
    if bad:
        raise TypeError(f"map must return the function's results; item {bad[0]} is "
                        f"{describe(out[bad[0]])}")
    return Robustness(tuple(scales), tuple(out))


# -- side by side ---------------------------------------------------------------------------------
def check_cards(cards: object) -> dict[str, Scorecard]:
    """``cards`` checked: a non-empty mapping of names to scorecards.

    Parameters
    ----------
    cards : mapping of str to Scorecard
        The cards to set side by side.

    Returns
    -------
    dict of str to Scorecard
        A copy, in the same order.

    Raises
    ------
    TypeError
        If ``cards`` is not a mapping, a key not a str or a value not a Scorecard.
    ValueError
        If ``cards`` is empty.
    """
    if not isinstance(cards, Mapping):
        raise TypeError(f"cards must be a mapping name -> Scorecard; got {describe(cards)}")
    if not cards:
        raise ValueError("cards must hold at least one Scorecard; got an empty mapping")
    for name, card in cards.items():
        if not isinstance(name, str):
            raise TypeError(f"cards: every key must be a str; got {describe(name)}")
        if not isinstance(card, Scorecard):
            raise TypeError(f"cards[{name!r}] must be a Scorecard; got {describe(card)}")
    return dict(cards)


def _show(value: float, unit: str) -> str:
    return "-" if math.isnan(value) else format_card_value(value, unit)


def _union_rows(cards: dict[str, Scorecard]) -> tuple[list[tuple[str, str]], dict]:
    """Quantities (with units) in first-seen order, and ``{name: {quantity: row}}``."""
    order, by_card = {}, {}
    for name, card in cards.items():
        by_card[name] = {r.quantity: r for r in card.rows()}
        for r in by_card[name].values():
            order.setdefault(r.quantity, r.unit)
    return list(order.items()), by_card


def scorecard_table(cards: Mapping[str, Scorecard]) -> str:
    """The cards side by side: one line per quantity, one column per controller.

    Parameters
    ----------
    cards : mapping of str to Scorecard
        Controller name -> its card (e.g. ``"case 1"``, ..., ``"mine"``), in column order.

    Returns
    -------
    str
        The table (``-`` for a value the card does not have, or nan).

    Raises
    ------
    TypeError
        If ``cards`` is not a mapping of str to Scorecard.
    ValueError
        If ``cards`` is empty.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.scorecard import score, scorecard_table
    >>> card = score(paper_case(1), quick=True, robustness=False)
    >>> print("\\n".join(scorecard_table({"case 1": card}).splitlines()[:3]))
    quantity                                 unit     case 1
    omega_b                                  Hz        266.0
    pm                                       deg        59.7
    """
    cards = check_cards(cards)
    quantities, by_card = _union_rows(cards)
    width = max(10, *(len(n) for n in cards))
    lines = [f"{'quantity':40s} {'unit':4s} " + " ".join(f"{n:>{width}s}" for n in cards)]
    for q, unit in quantities:
        cells = [_show(by_card[n][q].value, unit) if q in by_card[n] else "-" for n in cards]
        lines.append(f"{q:40s} {unit:4s} " + " ".join(f"{c:>{width}s}" for c in cells))
    return "\n".join(lines)


def write_scorecards_csv(cards: Mapping[str, Scorecard], path: Path | str) -> Path:
    """Write the cards as one tidy CSV: ``controller,quantity,value,unit,note``.

    Values are written with ``repr`` (full precision; ``nan``, ``inf`` as such). The file is
    written to a temporary name and renamed, never half written.

    Parameters
    ----------
    cards : mapping of str to Scorecard
        Controller name -> its card.
    path : path
        The CSV file; its folder is created.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    TypeError
        If ``cards`` is not a mapping of str to Scorecard or ``path`` not a path.
    ValueError
        If ``cards`` is empty.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.scorecard import score, write_scorecards_csv
    >>> card = score(paper_case(1), quick=True, robustness=False)
    >>> p = write_scorecards_csv({"case 1": card}, pathlib.Path(tempfile.mkdtemp()) / "s.csv")
    >>> p.read_text().splitlines()[1].split(",")[:2]
    ['case 1', 'omega_b']
    """
    cards = check_cards(cards)
    if not isinstance(path, str | Path):
        raise TypeError(f"path must be a str or a pathlib.Path; got {describe(path)}")
    path = Path(path)
    with atomic_open(path, newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("controller", "quantity", "value", "unit", "note"))
        for name, card in cards.items():
            for r in card.rows():
                w.writerow((name, r.quantity, repr(float(r.value)), r.unit, r.note))
    return path


# -- the scorecard notebook: its controller file and its targets ----------------------------------
#: The scorecard notebook's default controller, inside its output folder: Case 8, as the
#: ``design`` notebook writes it there.
DEFAULT_SPEC = "results/design_case8.json"
#: Artefact of the targets that hold only for the default controller, Case 8.
DEFAULT_SPEC_ARTEFACT = "Case 8 (default spec)"


def resolve_spec(spec_path: str, out_dir: Path | str) -> Path:
    """The controller file the scorecard notebook scores.

    Parameters
    ----------
    spec_path : str
        ``""``: Case 8, :data:`DEFAULT_SPEC` inside ``out_dir`` (the ``design`` notebook's
        output in the same folder); any other value: that file, a relative path taken from
        the working directory (the repository root under the runner and ``make``).
    out_dir : path
        The notebook's output folder.

    Returns
    -------
    pathlib.Path
        The file, absolute.

    Raises
    ------
    TypeError
        If ``spec_path`` is not a str.
    FileNotFoundError
        If the file does not exist (the message gives the path looked at and, for the
        default, which notebook writes it).
    """
    if not isinstance(spec_path, str):
        raise TypeError(f"spec_path must be a str (a controller file, or '' for Case 8); got "
                        f"{describe(spec_path)}")
    if not spec_path:
        path = (Path(out_dir) / DEFAULT_SPEC).resolve()
        if not path.is_file():
            raise FileNotFoundError(
                f"spec_path='' (the default) scores Case 8 from {path}, which does not exist: "
                f"the design notebook writes it; run it into the same output folder first "
                f"(make nb-design, or python -m resetlab.paper.runner design --out-dir "
                f"{Path(out_dir)}), or give spec_path a controller file")
        return path
    path = Path(spec_path).resolve()
    if not path.is_file():
        where = "" if Path(spec_path).is_absolute() else f" (relative to {Path.cwd()})"
        raise FileNotFoundError(f"spec_path={spec_path!r}: no such file {path}{where}; give a "
                                "controller file (resetlab.paper.spec), or '' for Case 8")
    return path


def _notebook_results(out: Path, stem: str) -> dict:
    """``{key: ResultRow}`` of ``<out>/results/<stem>.csv``."""
    path = out / "results" / f"{stem}.csv"
    if not path.is_file():
        raise FileNotFoundError(
            f"no results of the {stem} notebook at {path}: the scorecard's targets compare "
            f"with them; run {stem} into the same output folder first (make nb-{stem}, or "
            f"python -m resetlab.paper.runner {stem} --out-dir {out})")
    return {r.key: r for r in read_results(path)}


def _notebook_value(results: dict, key: tuple[str, int, str], stem: str) -> float:
    if key not in results:
        raise ValueError(f"results/{stem}.csv has no row {key}: the {stem} notebook no longer "
                         "writes what the scorecard compares with")
    return results[key].value


def constraint_rows(card: Scorecard, artefact: str, case: int = 8) -> list:
    """The automatic design's constraints checked on a card, as verdicts (1: holds).

    PM >= 60 deg, GM >= 6 dB, peak ``|S_er,1|`` <= 6 dB (on the sensitivity grid), and at
    most two resets per period over 20-300 Hz, simulated and predicted (no frequency of the
    scan with more than two).

    Parameters
    ----------
    card : Scorecard
        The controller's card.
    artefact : str
        The rows' artefact (:data:`DEFAULT_SPEC_ARTEFACT` for Case 8).
    case : int
        The rows' case number.

    Returns
    -------
    list of resetlab.paper.results.ResultRow
        Five verdicts.

    Raises
    ------
    TypeError
        If ``card`` is not a Scorecard.
    """
    if not isinstance(card, Scorecard):
        raise TypeError(f"card must be a Scorecard; got {describe(card)}")
    band = f"over {SCAN_GRID.f_min_hz:g}-{SCAN_GRID.f_max_hz:g} Hz"
    checks = (
        ("pm_at_least_60deg", card.pm_deg >= PM_MIN_DEG,
         f"PM {card.pm_deg:.2f} deg, bound {PM_MIN_DEG:g} deg"),
        ("gm_at_least_6db", card.gm_db >= GM_MIN_DB,
         f"GM {card.gm_db:.2f} dB, bound {GM_MIN_DB:g} dB"),
        ("peak_s_er1_at_most_6db", card.peak_s_er1_db <= S_PEAK_MAX_DB,
         f"peak |S_er,1| {card.peak_s_er1_db:.2f} dB on the sensitivity grid, bound "
         f"{S_PEAK_MAX_DB:g} dB"),
        ("simulated_resets_at_most_2_per_period", card.simulated_resets_max <= 2.0,
         f"largest simulated count {card.simulated_resets_max:g} {band}"),
        ("predicted_resets_at_most_2_per_period", card.predicted_resets_max <= 2.0,
         f"largest predicted count {card.predicted_resets_max:g} {band}, {N_HARMONICS} "
         "harmonics"))
    return [result(artefact, case, q, 1.0 if ok else 0.0, "verdict", note)
            for q, ok, note in checks]


def default_spec_rows(card: Scorecard, out_dir: Path | str) -> list:
    """Case 8's card against the ``design`` notebook's results, and its constraint verdicts.

    The card's omega_b, PM and GM minus ``results/design.csv``'s (the design's refined
    check), then :func:`constraint_rows`. Meaningful only for the default controller
    (:data:`DEFAULT_SPEC`, the design notebook's Case 8).

    Parameters
    ----------
    card : Scorecard
        Case 8's card.
    out_dir : path
        The folder holding the design notebook's ``results/design.csv``.

    Returns
    -------
    list of resetlab.paper.results.ResultRow
        Artefact :data:`DEFAULT_SPEC_ARTEFACT`, case 8.

    Raises
    ------
    TypeError
        If ``card`` is not a Scorecard.
    FileNotFoundError
        If ``results/design.csv`` is not in ``out_dir``.
    ValueError
        If it lacks a row compared.
    """
    if not isinstance(card, Scorecard):
        raise TypeError(f"card must be a Scorecard; got {describe(card)}")
    design = _notebook_results(Path(out_dir), "design")
    rows = []
    for q, ours, unit in (("omega_b", card.omega_b_hz, "Hz"), ("pm", card.pm_deg, "deg"),
                          ("gm", card.gm_db, "dB")):
        theirs = _notebook_value(design, ("design", 8, q), "design")
        rows.append(result(DEFAULT_SPEC_ARTEFACT, 8, f"{q}_difference_to_design",
                           ours - theirs, unit, f"card {ours:.4f} {unit}, design notebook "
                           f"{theirs:.4f} {unit} (refined on its own grid)"))
    return rows + constraint_rows(card, DEFAULT_SPEC_ARTEFACT)


# -- the paper's cases beside --------------------------------------------------------------------
#: The paper's cases a controller is scored beside (all seven unless fewer are asked for).
PAPER_CASES = (1, 2, 3, 4, 5, 6, 7)


def score_beside_cases(specs: Sequence[Path | str] = (), *,
                       cases: Sequence[int] = PAPER_CASES, quick: bool = False,
                       map: Callable = builtins.map) -> dict[str, Scorecard]:  # noqa: A002
    """Cards of the paper's cases (by default 1-7) and of each controller file, in that order.

    Parameters
    ----------
    specs : sequence of path
        Controller files (:func:`resetlab.paper.spec.load_spec`), each built on the
        calibrated stage. A file whose ``name`` is a paper case's (``"Case 7"``) is
        told apart by its file name (``"Case 7 (case7.json)"``), whether that case is
        scored or not; two files whose cards would have one name are refused (the cards
        are keyed by it: one would overwrite the other).
    cases : sequence of int
        The paper's cases scored beside the files, each of 1-7 once; their cards come
        first, in the paper's order. A paper case costs as much as a file (a full card
        takes seconds), so fewer cases score a file sooner.
    quick : bool
        The notebooks' quick grids (see :func:`score`).
    map : callable
        ``map(function, plants)`` for the plant variations of every card (see :func:`score`).

    Returns
    -------
    dict of str to Scorecard
        ``"Case 1"`` ... ``"Case 7"``, then the files' controllers.

    Raises
    ------
    TypeError
        If ``cases`` is not a sequence of int.
    ValueError
        If a case is not one of 1-7 or is given twice, or there is nothing to score (no
        case and no file).
    resetlab.paper.spec.SpecError, resetlab.paper.spec.SpecTypeError
        If a file is not a valid controller (naming the field), or two files give their
        cards one name (field ``name``, naming both files); before any loop is built.
    resetlab.loop.UnstableLoopError
        If a controller's base-linear loop is unstable on the stage.
    """
    scored = check_cases(cases)
    if not scored and not specs:
        raise ValueError("cases=() and no controller file: nothing to score; give a case of "
                         "1-7 or a file")
    case_names = [f"Case {k}" for k in PAPER_CASES]  # a file is told apart from each of them
    named: dict[str, tuple[Path, object]] = {}  # card name -> (file, spec), in file order
    read_from: dict[str, Path] = {}  # spec name -> the file it was read from
    for path in specs:
        spec = load_spec(path)
        if spec.name in read_from:
            same = Path(path).resolve() == read_from[spec.name].resolve()
            raise SpecError("name", (
                f"{spec.name!r} is given twice (the file is listed twice)" if same else
                f"{spec.name!r} is also the name of {read_from[spec.name]}") + ": every "
                "controller scored needs a name of its own (the cards are keyed by it, one "
                "would overwrite the other); rename one", str(path))
        read_from[spec.name] = Path(path)
        name = (spec.name if spec.name not in case_names
                else f"{spec.name} ({Path(path).name})")
        if name in named:  # a name of the form "Case 7 (case7.json)" given literally
            raise SpecError("name", f"the card {name!r} is also the card of "
                                    f"{named[name][0]}: rename one", str(path))
        named[name] = (Path(path), spec)
    loops = {f"Case {k}": paper_spec(k).loop() for k in scored}
    loops.update({name: spec.loop() for name, (_, spec) in named.items()})
    return {name: score(loop, quick=quick, map=map) for name, loop in loops.items()}


def check_cases(cases: object) -> list[int]:
    """``cases`` checked: distinct paper cases of 1-7, returned in the paper's order.

    Parameters
    ----------
    cases : sequence of int
        Paper cases, each of :data:`PAPER_CASES` at most once (empty: none).

    Returns
    -------
    list of int
        The cases, sorted.

    Raises
    ------
    TypeError
        If ``cases`` is not a sequence of int.
    ValueError
        If a case is not one of 1-7 or is given twice.
    """
    if isinstance(cases, str | bytes) or not isinstance(cases, Sequence) or not all(
            isinstance(k, numbers.Integral) and not isinstance(k, bool) for k in cases):
        raise TypeError(f"cases must be a sequence of int (paper cases of 1-7); got "
                        f"{describe(cases)}")
    bad = [int(k) for k in cases if k not in PAPER_CASES]
    if bad:
        raise ValueError(f"cases must be paper cases of 1-7; got {list(cases)} ({bad[0]} is "
                         "not one)")
    if len(set(cases)) != len(cases):
        raise ValueError(f"cases must name each case once; got {list(cases)}")
    return sorted(int(k) for k in cases)


if __name__ == "__main__":  # the command line lives in scorecard_cli, on this module's names
    from resetlab.paper.scorecard_cli import main

    raise SystemExit(main())
