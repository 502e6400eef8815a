"""Case 8: the best CgLp + shaping-filter design under the paper's own constraints.

The paper's Case 7 (Table II's 20 deg CgLp, Table IV's shaping filter, Table V's
tracking controller) was tuned by hand. This module searches the same structure
(the dual loop of Sec. III with the NRC damping loop, the integrator corner, the
second notch and the low-pass filter held at Case 7's values) for the largest
open-loop crossover ``omega_b`` (Eq. 12) under the paper's constraints:

- ``PM >= 60 deg`` and ``GM >= 6 dB`` (the tuning rule of Sec. IV-A);
- ``max |S_er,1| <= 6 dB`` (the sensitivity-peak constraint of Sec. IV-B);
- two resets per period from 20 to 300 Hz (Sec. IV-B/C, the HOSIDF assumption),
  predicted by the pseudo-sensitivity (:meth:`resetlab.loop.ResetLoop.pseudo_sensitivity`,
  :data:`N_HARMONICS` odd harmonics) and counted on the simulated sampled loop;
- a stable base-linear closed loop and a stable shaping filter.

**What is searched** (:data:`SEARCH_SPACE`, in the paper's units): the CgLp (phase
lead ``phase_lead_deg`` at its design crossover ``f_c_hz``, the lead corner as a ratio
``f_l_ratio = f_l/f_c``, the reset factor ``gamma``; ``omega_f`` follows from
:func:`resetlab.design_cglp` without the shaping filter, as Table II was designed),
the shaping filter of Eq. (22)-(24) (``f_L_hz``, ``f_H_ratio = f_H/f_L``, ``lam``,
``Q``; the second-order fit of the fractional part, as the paper; ``f_H`` at most
:data:`F_H_MAX_HZ`), and the first notch (``f_N1_hz``, ``Q_11``, ``Q_12``, within
:func:`resetlab.paper.tuning.tune_case`'s box around Table V: +-10 % in frequency,
+-30 % in Q, for the reason given there). Table IV's ``phi_l`` is the CgLp's phase
lead, not a parameter of the filter. ``k_p`` is not searched: at each point it is
the largest gain meeting PM, GM and the |S| peak on the sampled loop
(:func:`resetlab.margins.max_admissible_gain` for PM and GM, then bisection on the
|S| peak; ``L_1`` scales exactly with ``k_p``), as in the paper's procedure and
``tune_case``. The notch goes into the global search rather than a ``tune_loop``
call per point: one Nelder-Mead run costs about a hundred loop evaluations, and
the global search affords one per point.

**The optimiser** is :func:`scipy.optimize.differential_evolution` with a fixed
seed, ``updating="deferred"`` (so that the result does not depend on how a
generation is evaluated) and ``workers`` a map-like callable (``map``: the builtin,
or a Dask sweep), its first population member Case 7. Frequencies, Q factors and
ratios are searched in log coordinates. DE's own polish (L-BFGS-B) is off: the
objective is piecewise (the penalties), where a gradient has nothing to follow.
Instead a compass search polishes DE's best point (steps of 4 % of each
parameter's range along each axis, halved down to 0.25 % when no step improves;
each iteration's 22 points go through ``map`` too).

**Constraints** sit in the objective as a feasibility filter with a graded penalty
(Deb's rule in one number): a feasible point costs ``-omega_b/(2 pi 1000 rad/s)``
(below 0); an infeasible one ``1 + p + s``, ``p`` the offset of its first failing
check (:data:`PENALTIES`: an unreachable CgLp, an unstable or out-of-range shaping
filter, no admissible gain, an unstable base-linear loop, predicted multiple
resets, a diverging or multiply-resetting simulation; ``"error"``, counted in the
history, where an analysis raises a ``ValueError`` or an arithmetic error) and ``s``
the share of the band where it resets more than twice, so that every feasible
point beats every infeasible one and, among infeasible ones, those nearer to
feasibility win. PM, GM and the |S| peak hold by construction of ``k_p``. scipy's
own ``constraints=`` is not used: it evaluates them apart from the objective, in
the calling process, which a parallel ``map`` would not speed up.

**The simulated count of resets is a constraint too.** The pseudo-sensitivity predicts
multiple resets with :data:`N_HARMONICS` odd harmonics (fewer harmonics miss more of the
multiple resets that simulation shows on the paper's Cases 4 and 5, and even 31 miss some),
and a search on the prediction alone finds designs that meet every predicted constraint and
reset four to six times per period in simulation. So each point that passes the prediction
is simulated too (the sampled 30 us loop of :mod:`resetlab.sim` at :data:`BUDGETS`'
``n_simulated`` log-spaced frequencies over 20-300 Hz), and its resets counted.

**Afterwards** the best distinct feasible points of the whole history (Chebyshev
distance at least :data:`DISTINCT` in the normalised box) are refined (the gain
recomputed on a fine grid with refined margins and |S| peak, the predicted resets
counted on a dense grid) and confirmed by simulation (:func:`confirm_by_simulation`:
resets per period at 40 other log-spaced frequencies over 20-300 Hz, and omega_b, PM,
GM and the |S| peak measured from sine responses as a lab would,
:mod:`resetlab.experiment`). The winner is the best candidate that passes: with
``confirm="resets"`` (the default) two simulated resets per period everywhere; with
``confirm="margins"`` also the measured PM, GM and |S| peak, its gain lowered
(2 % steps, then bisection) until they hold. The describing function is optimistic on
strongly resetting designs (the measured phase of ``L`` near the crossover departs from the
HOSIDF's, with any sample time: the ``design`` notebook shows the measured and predicted
margins of the committed Case 8), and measured that way the PM is not monotonic in the gain,
so the lowered gain is one that holds, not always the largest.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq, differential_evolution, minimize_scalar

from .._validate import count, describe, positive_scalar
from ..cglp import CgLp
from ..experiment import measure_resets, measure_responses
from ..loop import DualLoop, ResetLoop, UnstableLoopError
from ..margins import LoopMargins, crossover, loop_margins, max_admissible_gain
from ..sim import SimulationDivergedError
from ..units import db_to_mag, deg_to_rad, hz_to_rad, mag_to_db, rad_to_deg, rad_to_hz
from .cases import PHASE_LEAD_DEG, SAMPLE_TIME, case_cglp, paper_spec
from .results import claim, result
from .spec import CgLpPhaseLead, ControllerSpec, PaperShaping, SpecError, TrackingBlock
from .stage import load_stage
from .tuning import tune_case

__all__ = [
    "PM_MIN_DEG",
    "GM_MIN_DB",
    "S_PEAK_MAX_DB",
    "RESETS_BAND_HZ",
    "N_HARMONICS",
    "F_H_MAX_HZ",
    "SEARCH_SPACE",
    "DISTINCT",
    "BUDGETS",
    "PENALTIES",
    "Evaluation",
    "ConstraintCheck",
    "SimulationCheck",
    "Candidate",
    "OptimisationHistory",
    "AutoDesign",
    "Baseline",
    "case7_parameters",
    "build_loop",
    "evaluate_design",
    "check_constraints",
    "confirm_by_simulation",
    "result_rows",
    "design_case8",
    "design_spec",
    "omega_b_of_cost",
    "case7_constrained",
    "case7_baselines",
]

#: The paper's tuning rule (Sec. IV-A) and sensitivity-peak constraint (Sec. IV-B).
PM_MIN_DEG = 60.0
GM_MIN_DB = 6.0
S_PEAK_MAX_DB = 6.0
#: Band where two resets per period are required [Hz] (around the paper's 80-160 Hz
#: problem band; the multiple_reset notebook's scan).
RESETS_BAND_HZ = (20.0, 300.0)
#: Odd harmonics up to this order in the reset prediction (see the module docstring).
N_HARMONICS = 31
#: Highest upper corner of the shaping filter [Hz]: half the 16.7 kHz Nyquist frequency of
#: the 30 us controller, so that Tustin keeps the filter's shape.
F_H_MAX_HZ = 8000.0
#: Smallest Chebyshev distance, in the search box normalised to [0, 1], between two
#: designs counted as distinct (a tenth of the range of at least one parameter).
DISTINCT = 0.1

#: The searched parameters: name -> (low, high, scale), in the paper's units. ``f_l_ratio``
#: is ``f_l/f_c`` (Table II's omega_l over the CgLp's design crossover; Case 7: 0.55),
#: ``f_H_ratio`` is ``f_H/f_L`` (Table IV; Case 7: 4). The notch box is tune_case's: Table
#: V's value /1.1..*1.1 (frequency) and /1.3..*1.3 (Q factors).
SEARCH_SPACE: dict[str, tuple[float, float, str]] = {
    "phase_lead_deg": (5.0, 40.0, "lin"),
    "f_c_hz": (250.0, 500.0, "log"),
    "f_l_ratio": (0.15, 1.0, "log"),
    "gamma": (-0.5, 0.5, "lin"),
    "f_L_hz": (50.0, 1000.0, "log"),
    "f_H_ratio": (1.5, 20.0, "log"),
    "lam": (-2.0, 0.5, "lin"),
    "Q": (0.5, 3.0, "log"),
    "f_N1_hz": (1000.0 / 1.1, 1000.0 * 1.1, "log"),
    "Q_11": (1.0571 / 1.3, 1.0571 * 1.3, "log"),
    "Q_12": (0.7 / 1.3, 0.7 * 1.3, "log"),
}
_NAMES = tuple(SEARCH_SPACE)
_NOTCH = ("f_N1_hz", "Q_11", "Q_12")

#: Budgets of :func:`design_case8`: DE's population multiplier and generation limit, the
#: search's grids (margins: points over 10-5000 Hz; predicted resets: points over 20-300 Hz;
#: simulated resets: frequencies over 20-300 Hz), the compass polish's evaluations, the
#: candidates to confirm, and the evaluations of :func:`case7_constrained`'s compass search.
BUDGETS: dict[str, dict[str, int]] = {
    "quick": {"popsize": 3, "maxiter": 3, "n_margins": 600, "n_resets": 16, "n_simulated": 12,
              "polish_evaluations": 44, "n_confirm": 3, "constrained_evaluations": 44},
    "full": {"popsize": 8, "maxiter": 60, "n_margins": 1200, "n_resets": 40, "n_simulated": 24,
             "polish_evaluations": 880, "n_confirm": 3, "constrained_evaluations": 400},
}

#: Penalty offsets of the failing checks, in the order they are made (last first): the cost
#: of an infeasible point is ``1 + offset + share`` (share of its band in [0, 1]).
PENALTIES: dict[str, float] = {"simulated resets": 0.0, "diverged": 1.0, "resets": 1.0,
                               "unstable": 2.0, "no gain": 2.5, "shaping": 2.8, "cglp": 3.0,
                               "error": 3.5}

_F_MARGINS_HZ = (10.0, 5000.0)
_N_MARGINS_FINE = 3000  # the refinement grid over _F_MARGINS_HZ
_N_RESETS_FINE = 120  # the refined reset prediction over RESETS_BAND_HZ
_N_CONFIRM_FREQUENCIES = 40  # the confirmation's simulated frequencies over RESETS_BAND_HZ
_OMEGA_NORM = hz_to_rad(1000.0)  # the cost's scale [rad/s]
_S_MAX = float(db_to_mag(S_PEAK_MAX_DB))
_PM_MIN = float(deg_to_rad(PM_MIN_DEG))
_GM_MIN = float(db_to_mag(GM_MIN_DB))
#: A margin constraint is reported binding when its slack is below this (PM [deg], GM [dB],
#: |S| [dB]).
_BINDING = {"pm": 0.05, "gm": 0.02, "s_peak": 0.02}
#: Steps of the local scan around the winner, in the normalised box.
_SCAN_STEPS = (-0.05, -0.02, 0.02, 0.05)
#: First and last step of the compass polish, in the normalised box.
_POLISH_STEPS = (0.04, 0.0025)


# -- results ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Evaluation:
    """One point of the search as the optimiser sees it (sampled grids, no refinement).

    Attributes
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units).
    k_p : float
        The gain: the largest meeting PM, GM and the |S| peak on the grid (or the one
        given to :func:`evaluate_design`); 0 when none does [-].
    omega_b_hz : float
        First 0 dB crossing of the sampled ``L_1`` at ``k_p`` (nan without a gain) [Hz].
    gain_limit : str
        What stops ``k_p`` from growing: ``"pm"``, ``"gm"`` or ``"s_peak"`` (``"given"``
        for a given ``k_p``, ``""`` without a gain).
    resets_max : int
        Largest predicted resets per period over the prediction grid (0 if not computed).
    resets_share : float
        Share of the prediction grid with more than two predicted resets [-].
    simulated_resets_max : float
        Largest simulated mean resets per period over the simulation grid (nan if not run).
    reason : str
        ``""`` when feasible, else the first failing check (a key of :data:`PENALTIES`).
    cost : float
        The objective: ``-omega_b/(2 pi 1000 rad/s)`` when feasible, else
        ``1 + penalty + share``.
    """

    parameters: dict[str, float]
    k_p: float
    omega_b_hz: float
    gain_limit: str
    resets_max: int
    resets_share: float
    simulated_resets_max: float
    reason: str
    cost: float

    @property
    def feasible(self) -> bool:
        """True when every constraint holds on the search's grids."""
        return self.reason == ""


@dataclass(frozen=True)
class ConstraintCheck:
    """The constraints checked on a loop with refined margins (:func:`check_constraints`).

    Attributes
    ----------
    omega_b_hz, pm_deg, gm_db : float
        Crossover [Hz], phase margin [deg], gain margin [dB] (refined, Eq. 12).
    s_peak_db : float
        Peak of ``|S_er,1|`` [dB] (refined).
    f_s_peak_hz : float
        Where the peak is [Hz].
    resets_max : int
        Largest predicted resets per period over the reset band.
    f_multiple_resets_hz : tuple
        ``(lowest, highest)`` frequency with more than two predicted resets [Hz], or ().
    stable : bool
        Base-linear closed loop stable.
    slack : dict
        ``pm`` [deg], ``gm`` [dB], ``s_peak`` [dB] beyond their bounds (negative: violated)
        and ``resets`` (2 minus the largest predicted count).
    violated : tuple of str
        The constraints that fail (``pm``, ``gm``, ``s_peak``, ``resets``, ``stability``).
    binding : tuple of str
        The margin constraints within their tolerance of the bound (PM 0.05 deg, GM
        0.02 dB, |S| 0.02 dB).
    """

    omega_b_hz: float
    pm_deg: float
    gm_db: float
    s_peak_db: float
    f_s_peak_hz: float
    resets_max: int
    f_multiple_resets_hz: tuple
    stable: bool
    slack: dict[str, float]
    violated: tuple[str, ...]
    binding: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """True when every constraint holds."""
        return not self.violated


@dataclass(frozen=True, eq=False)
class SimulationCheck:
    """The virtual experiment on one design (:func:`confirm_by_simulation`).

    Attributes
    ----------
    f_hz : ndarray
        Measurement frequencies over the reset band (coherent) [Hz].
    resets_per_period : ndarray
        Simulated mean resets per period there.
    two_resets : bool
        Exactly two resets per period at every one of them.
    omega_b_hz, pm_deg, gm_db : float
        Measured crossover [Hz], phase margin [deg] and gain margin [dB] (first harmonics
        of sine responses near the predicted crossings, interpolated); nan if not measured.
    s_peak_db : float
        Largest measured ``|E_1/R_1|`` near the predicted |S| peak [dB] (nan if not
        measured).
    dt : float
        Sample time of the simulated loop [s].
    """

    f_hz: NDArray[np.float64]
    resets_per_period: NDArray[np.float64]
    two_resets: bool
    omega_b_hz: float
    pm_deg: float
    gm_db: float
    s_peak_db: float
    dt: float

    @property
    def resets_max(self) -> float:
        """Largest simulated resets per period over the band."""
        return float(self.resets_per_period.max())

    @property
    def margins_ok(self) -> bool:
        """Measured PM >= 60 deg, GM >= 6 dB and |S| peak <= 6 dB."""
        return bool(self.pm_deg >= PM_MIN_DEG and self.gm_db >= GM_MIN_DB
                    and self.s_peak_db <= S_PEAK_MAX_DB)


@dataclass(frozen=True, eq=False)
class Candidate:
    """A refined design of the search: parameters, gain, loop, checks and simulation.

    Attributes
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units).
    k_p : float
        The gain [-]: the largest meeting the refined PM, GM and |S| peak (with
        ``confirm="margins"``, also the measured ones).
    loop : DualLoop
        The loop at ``k_p``.
    check : ConstraintCheck
        The constraints with refined margins.
    simulation : SimulationCheck or None
        The virtual experiment (None when the refined check failed, so it was not run).
    search_omega_b_hz : float
        The crossover the search saw (sampled grid, before refinement) [Hz].
    k_p_predicted : float
        The gain from the refined prediction alone [-] (equal to ``k_p`` unless the
        measured margins lowered it).
    """

    parameters: dict[str, float]
    k_p: float
    loop: DualLoop
    check: ConstraintCheck
    simulation: SimulationCheck | None
    search_omega_b_hz: float
    k_p_predicted: float

    @property
    def confirmed(self) -> bool:
        """Refined constraints met and two simulated resets per period everywhere."""
        return self.check.ok and self.simulation is not None and self.simulation.two_resets

    @property
    def margins_confirmed(self) -> bool:
        """Confirmed, and the measured PM, GM and |S| peak meet their bounds too."""
        return self.confirmed and self.simulation.margins_ok


@dataclass(frozen=True)
class OptimisationHistory:
    """What the search did.

    Attributes
    ----------
    budget : str
        ``"quick"`` or ``"full"``.
    seed : int
        The DE seed.
    popsize, maxiter : int
        DE's population multiplier and generation limit.
    evaluations : int
        Objective evaluations (DE's ``nfev`` and the polish's).
    generations : int
        DE generations run.
    time_s : float
        Wall time of the search [s].
    total_time_s : float
        Wall time of :func:`design_case8` [s] (search, confirmation, local scan).
    feasible : int
        Feasible evaluations.
    rejected : dict
        Infeasible evaluations by reason.
    best_cost : tuple of float
        Best cost after each generation.
    best_rejected_hz : dict
        The largest ``omega_b`` [Hz] among evaluations rejected for each reason where a
        gain was admissible.
    polish_evaluations : int
        Evaluations of the compass polish after DE (included in ``evaluations``).
    polish_gain_hz : float
        How much the polish raised the best search-grid omega_b [Hz].
    candidates_tried : int
        Candidates refined and simulated before ``n_confirm`` passed.
    message : str
        DE's message.
    """

    budget: str
    seed: int
    popsize: int
    maxiter: int
    evaluations: int
    generations: int
    time_s: float
    total_time_s: float
    feasible: int
    rejected: dict[str, int]
    best_cost: tuple[float, ...]
    best_rejected_hz: dict[str, float]
    polish_evaluations: int
    polish_gain_hz: float
    candidates_tried: int
    message: str


@dataclass(frozen=True, eq=False)
class AutoDesign:
    """Case 8: the winner of :func:`design_case8`, in the paper's units.

    Attributes
    ----------
    parameters : dict
        The design in the searched parameters (:data:`SEARCH_SPACE` names, paper units).
    k_p : float
        Its tracking gain [-].
    controller : resetlab.paper.spec.ControllerSpec
        The design as a controller (:func:`design_spec`, named "Case 8"): what
        ``make design`` writes; its ``loop()`` is :attr:`loop`, bit for bit.
    loop : DualLoop
        The loop, checked stable.
    margins : LoopMargins
        ``loop.margins`` on the fine grid (refined).
    s_peak_db : float
        Peak of ``|S_er,1|`` [dB] (refined).
    resets_max : int
        Largest predicted resets per period over 20-300 Hz (:data:`N_HARMONICS`).
    binding : tuple of str
        The constraints that bind at the optimum: the margin constraints at their bound
        (``pm``, ``gm``, ``s_peak``; ``measured pm`` etc. with ``confirm="margins"``),
        and the checks that rejected a neighbour with a larger ``omega_b`` in the local
        scan (``resets``, ``simulated resets``, ...; see ``local_scan``).
    at_bounds : tuple of str
        Searched parameters within 0.5 % of the box's range of one of its ends.
    local_scan : dict
        ``reason -> (omega_b_hz, parameter, step)``: the best neighbour of the winner
        (one parameter moved by ``step`` of its normalised range, the gain the largest
        admissible) rejected for that reason with a larger ``omega_b`` than the winner's
        on the search grid (``"feasible"``: an accepted one, which the search missed).
    check : ConstraintCheck
        The refined constraint check.
    simulation : SimulationCheck
        The virtual experiment on the winner.
    runner_ups : tuple of Candidate
        The other candidates refined and simulated, in the search's order (confirmed or
        not).
    history : OptimisationHistory
        The optimiser's summary.
    """

    parameters: dict[str, float]
    k_p: float
    controller: ControllerSpec = field(repr=False)
    loop: DualLoop = field(repr=False)
    margins: LoopMargins = field(repr=False)
    s_peak_db: float
    resets_max: int
    binding: tuple[str, ...]
    at_bounds: tuple[str, ...]
    local_scan: dict = field(repr=False)
    check: ConstraintCheck = field(repr=False)
    simulation: SimulationCheck = field(repr=False)
    runner_ups: tuple[Candidate, ...] = field(repr=False)
    history: OptimisationHistory = field(repr=False)

    @property
    def omega_b_hz(self) -> float:
        """The crossover ``omega_b`` [Hz] (refined)."""
        return float(rad_to_hz(self.margins.omega_b))

    @property
    def pm_deg(self) -> float:
        """The phase margin [deg] (refined)."""
        return float(rad_to_deg(self.margins.phase_margin))

    @property
    def gm_db(self) -> float:
        """The gain margin [dB] (refined)."""
        return float(mag_to_db(self.margins.gain_margin))


@dataclass(frozen=True, eq=False)
class Baseline:
    """A Case 7 baseline for :func:`design_case8` (:func:`case7_baselines`).

    Attributes
    ----------
    name : str
        ``"table_v"``, ``"tuned"`` or ``"constrained"``.
    description : str
        What it is.
    parameters : dict
        Its searched parameters (:data:`SEARCH_SPACE` names).
    k_p : float
        Its gain [-].
    loop : DualLoop
        Its loop.
    check : ConstraintCheck
        The constraints on it (refined).
    simulation : SimulationCheck or None
        The virtual experiment on it (None if not run).
    """

    name: str
    description: str
    parameters: dict[str, float]
    k_p: float
    loop: DualLoop
    check: ConstraintCheck
    simulation: SimulationCheck | None

    @property
    def omega_b_hz(self) -> float:
        """Its crossover [Hz] (refined)."""
        return self.check.omega_b_hz


# -- the design's blocks ----------------------------------------------------------------------
class _Infeasible(Exception):
    """A design that cannot be built (``reason`` a key of :data:`PENALTIES`)."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason


def _check_parameters(parameters: object) -> dict[str, float]:
    """The searched parameters, checked: every name of SEARCH_SPACE, finite numbers."""
    if not isinstance(parameters, Mapping):
        raise TypeError(f"parameters must be a dict with the keys of SEARCH_SPACE; got "
                        f"{describe(parameters)}")
    missing = [n for n in _NAMES if n not in parameters]
    extra = [n for n in parameters if n not in SEARCH_SPACE]
    if missing or extra:
        raise ValueError(f"parameters must have exactly the keys of SEARCH_SPACE; missing "
                         f"{missing}, unknown {extra}")
    out = {}
    for n in _NAMES:
        v = parameters[n]
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ValueError(f"parameters[{n!r}] must be a finite real number; got "
                             f"{describe(v)}")
        out[n] = float(v)
    for n in ("f_c_hz", "f_l_ratio", "f_L_hz", "Q", "f_N1_hz", "Q_11", "Q_12"):
        if out[n] <= 0:
            raise ValueError(f"parameters[{n!r}] must be > 0; got {out[n]!r}")
    if out["f_H_ratio"] <= 1.0:
        raise ValueError(f"parameters['f_H_ratio'] (f_H/f_L) must be > 1; got "
                         f"{out['f_H_ratio']!r}")
    if not -1.0 < out["gamma"] <= 1.0:
        raise ValueError(f"parameters['gamma'] must be in (-1, 1]; got {out['gamma']!r}")
    return out


def _design_crossover(cg: CgLp, phase_lead: float) -> float:
    """The lowest frequency in 100-1000 Hz where the CgLp's first-harmonic phase is
    ``phase_lead`` [rad/s] (the cglp_hosidf notebook's design crossover of Table II)."""
    w = hz_to_rad(np.geomspace(100.0, 1000.0, 400))
    ph = np.angle(cg.hosidf(w, 1)) - phase_lead
    k = int(np.flatnonzero(np.sign(ph[:-1]) != np.sign(ph[1:]))[0])
    return float(brentq(lambda x: np.angle(cg.hosidf(np.array([x]), 1)[0]) - phase_lead,
                        w[k], w[k + 1], xtol=1e-13 * w[k], rtol=1e-15))


def case7_parameters() -> dict[str, float]:
    """Case 7 in the searched parameters (:data:`SEARCH_SPACE`): Tables II, IV and V.

    The design crossover ``f_c_hz`` is where Table II's 20 deg CgLp has 20 deg of phase
    (329.6 Hz, on the rising side), so that :func:`build_loop` gives back Table II's
    omega_f (882.7832 Hz) from ``phase_lead_deg``, ``f_c_hz`` and ``f_l_ratio``.

    Returns
    -------
    dict
        ``name -> value`` for every key of :data:`SEARCH_SPACE`.

    Examples
    --------
    >>> from resetlab.paper.autodesign import case7_parameters
    >>> p = case7_parameters()
    >>> p["phase_lead_deg"], round(p["f_c_hz"], 1), p["lam"], p["f_N1_hz"]
    (20.0, 329.6, -0.9, 1000.0)
    """
    spec, lead = _case7(), PHASE_LEAD_DEG[7]
    f_c = float(rad_to_hz(_design_crossover(case_cglp(7), deg_to_rad(lead))))
    s, n1 = spec.shaping, spec.tracking.notches[0]
    return {"phase_lead_deg": float(lead), "f_c_hz": f_c,
            "f_l_ratio": spec.reset.f_l_hz / f_c, "gamma": spec.reset.gamma, "f_L_hz": s.f_L_hz,
            "f_H_ratio": s.f_H_hz / s.f_L_hz, "lam": s.lam, "Q": s.Q, "f_N1_hz": n1.f_hz,
            "Q_11": n1.q_num, "Q_12": n1.q_den}


@lru_cache(maxsize=1)
def _case7() -> ControllerSpec:
    """The paper's Case 7 (its file), which a design keeps but for its searched blocks."""
    return paper_spec(7)


def _tracking(p: dict[str, float], k_p: float) -> TrackingBlock:
    """Case 7's tracking controller with the gain and first notch of ``p``."""
    t = replace(_case7().tracking, k_p=float(k_p))
    return t.with_notch(0, f_hz=p["f_N1_hz"], q_num=p["Q_11"], q_den=p["Q_12"])


def _blocks(p: dict[str, float]) -> tuple[CgLpPhaseLead, PaperShaping]:
    """The CgLp and shaping blocks of ``p``; :class:`_Infeasible` if one cannot be built."""
    try:
        reset = CgLpPhaseLead(p["phase_lead_deg"], p["f_c_hz"], p["f_l_ratio"] * p["f_c_hz"],
                              p["gamma"])
    except SpecError as exc:
        raise _Infeasible("cglp", str(exc)) from None
    f_l, f_h = p["f_L_hz"], p["f_L_hz"] * p["f_H_ratio"]
    if f_h > F_H_MAX_HZ * (1 + 1e-12):
        raise _Infeasible("shaping", f"f_H = {f_h:.1f} Hz is above {F_H_MAX_HZ:g} Hz")
    return reset, PaperShaping(f_l, f_h, p["lam"], p["Q"], 2)


def _design(p: dict[str, float], k_p: float, name: str = "design",
            description: str = "") -> ControllerSpec:
    """The controller of ``p`` at gain ``k_p``: Case 7's file with the searched blocks."""
    reset, shaping = _blocks(p)
    return replace(_case7(), name=name, description=description, tracking=_tracking(p, k_p),
                   reset=reset, shaping=shaping)


def _loop(plant, p: dict[str, float], k_p: float) -> DualLoop:
    """The loop of ``p`` at gain ``k_p`` (its controller's ``loop``, the blocks remembered
    across gains); :class:`_Infeasible` if its shaping filter is unstable."""
    loop = _design(p, k_p).loop(plant, check_stability=False)
    if np.any(np.real(loop.shaping.poles()) >= 0):
        raise _Infeasible("shaping", "the shaping filter has a pole in the right half-plane")
    return loop


def _plant(plant):
    """``plant``, or the calibrated stage for None; a TypeError for what is no plant."""
    if plant is None:
        return load_stage()
    if not callable(plant):
        raise TypeError(f"plant must be a plant object or a python-control LTI; got "
                        f"{describe(plant)}")
    return plant


def build_loop(parameters: Mapping[str, float], k_p: float, plant=None,
               check_stability: bool = True) -> DualLoop:
    """The dual loop of a design: Case 7 with the CgLp, shaping filter and notch of ``parameters``.

    Parameters
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units), e.g.
        :func:`case7_parameters`.
    k_p : float
        Tracking gain [-], > 0.
    plant : optional
        The plant; default the calibrated stage (:func:`resetlab.paper.load_stage`).
    check_stability : bool
        Raise :class:`~resetlab.loop.UnstableLoopError` if the base-linear loop is unstable.

    Returns
    -------
    DualLoop

    Raises
    ------
    TypeError, ValueError
        If ``parameters`` is not a dict with every key of :data:`SEARCH_SPACE` (finite,
        positive where a frequency, ratio or Q), ``k_p`` is not > 0, the CgLp's phase
        lead cannot be reached at ``f_c_hz``, or the shaping filter is unstable or its
        ``f_H`` above :data:`F_H_MAX_HZ`.

    Examples
    --------
    Case 7 rebuilt from its parameters:

    >>> import numpy as np
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.autodesign import build_loop, case7_parameters
    >>> w = np.geomspace(1e2, 3e4, 2000)
    >>> a = build_loop(case7_parameters(), 1.2129).open_loop(w)
    >>> bool(np.allclose(a, paper_case(7).open_loop(w), rtol=1e-9))
    True
    """
    p = _check_parameters(parameters)
    k = positive_scalar(k_p, "k_p", unit="1")
    plant = _plant(plant)
    try:
        loop = _loop(plant, p, k)
    except _Infeasible as exc:
        raise ValueError(f"parameters {p!r}: {exc}") from None
    if check_stability:
        loop.check_stable()
    return loop


def design_spec(parameters: Mapping[str, float], k_p: float, name: str,
                description: str = ""):
    """A design as a controller file's contents (:mod:`resetlab.paper.spec`).

    How the search vector maps onto a controller: Case 7's file
    (:func:`resetlab.paper.paper_spec`) with the CgLp by phase lead (``phase_lead_deg`` at
    ``f_c_hz``, ``f_l_hz = f_l_ratio f_c_hz``, ``gamma``), the paper's shaping filter
    (``f_H_hz = f_H_ratio f_L_hz``, second-order fit), and ``k_p`` and the first notch of
    ``parameters`` in its tracking controller; its NRC, integrator, second notch and
    low-pass are Case 7's. Every loop of the search is such a controller's ``loop``.

    Parameters
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units).
    k_p : float
        Tracking gain [-], > 0.
    name : str
        The controller's name.
    description : str
        Its description.

    Returns
    -------
    resetlab.paper.spec.ControllerSpec

    Raises
    ------
    TypeError, ValueError
        As :func:`build_loop`.
    """
    p = _check_parameters(parameters)
    k = positive_scalar(k_p, "k_p", unit="1")
    try:
        return _design(p, k, name, description)
    except _Infeasible as exc:
        raise ValueError(f"parameters {p!r}: {exc}") from None


# -- the gain and the objective -----------------------------------------------------------------
def _s_peak(L: NDArray) -> float:
    return float(np.max(np.abs(1.0 / (1.0 + L))))


def _gain(omega: NDArray, L: NDArray) -> tuple[float, str]:
    """The largest gain of the unit loop ``L`` meeting PM, GM and the |S| peak on the grid,
    and which constraint stops it (0, "" if none)."""
    c = max_admissible_gain(omega, L, _PM_MIN, _GM_MIN)
    if c <= 0:
        return 0.0, ""
    if _s_peak(c * L) <= _S_MAX:
        m = loop_margins(omega, c * L)
        pm_slack = rad_to_deg(m.phase_margin) - PM_MIN_DEG
        gm_slack = mag_to_db(m.gain_margin) - GM_MIN_DB
        return c, "pm" if pm_slack <= gm_slack else "gm"
    lo, hi = 0.01 * c, c
    if _s_peak(lo * L) > _S_MAX:
        return 0.0, ""
    while hi / lo > 1.0 + 1e-10:  # the |S| peak grows with the gain near the crossover
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if _s_peak(mid * L) <= _S_MAX else (lo, mid)
    try:  # a lower gain can break PM or GM on a conditional loop, or lose the crossover
        m = loop_margins(omega, lo * L)
    except ValueError:
        return 0.0, ""
    if m.phase_margin < _PM_MIN or m.gain_margin < _GM_MIN:
        return 0.0, ""
    return lo, "s_peak"


def _resets(loop: ResetLoop, omega: NDArray) -> NDArray:
    return loop.pseudo_sensitivity(omega, N_HARMONICS).resets_per_period


def _to_x(name: str, value: float) -> float:
    return math.log(value) if SEARCH_SPACE[name][2] == "log" else float(value)


def _from_x(name: str, x: float) -> float:
    return math.exp(x) if SEARCH_SPACE[name][2] == "log" else float(x)


def _unit(p: Mapping[str, float], names: tuple[str, ...] = _NAMES) -> NDArray:
    """``p`` in the search box normalised to [0, 1] (log coordinates where searched so)."""
    lo = np.array([_to_x(n, SEARCH_SPACE[n][0]) for n in names])
    hi = np.array([_to_x(n, SEARCH_SPACE[n][1]) for n in names])
    return (np.array([_to_x(n, p[n]) for n in names]) - lo) / (hi - lo)


def _infeasible(p: dict[str, float], reason: str, k_p: float = 0.0, wb: float = math.nan,
                limit: str = "", resets_max: int = 0, share: float = 0.0,
                simulated: float = math.nan, sim_share: float = 0.0) -> Evaluation:
    """An infeasible point: cost ``1 + penalty of the reason + the share of its band``."""
    return Evaluation(p, k_p, wb, limit, resets_max, share, simulated, reason,
                      1.0 + PENALTIES[reason] + share + sim_share)


class _Objective:
    """The search's objective; picklable, so that a Dask map can ship it to its workers.

    ``evaluate(x)`` is the :class:`Evaluation` of the point ``x`` (DE's coordinates: the
    log of log-scale parameters) holding the ``free`` parameters, the others ``fixed``.
    """

    def __init__(self, plant, n_margins: int, n_resets: int, n_simulated: int,
                 free: tuple[str, ...] = _NAMES, fixed: dict[str, float] | None = None) -> None:
        self.plant = plant
        self.omega = hz_to_rad(np.geomspace(*_F_MARGINS_HZ, n_margins))
        self.omega_resets = hz_to_rad(np.geomspace(*RESETS_BAND_HZ, n_resets))
        self.omega_sim = hz_to_rad(np.geomspace(*RESETS_BAND_HZ, n_simulated))
        self.free = tuple(free)
        self.fixed = dict(fixed or {})

    def bounds(self) -> list[tuple[float, float]]:
        return [(_to_x(n, SEARCH_SPACE[n][0]), _to_x(n, SEARCH_SPACE[n][1])) for n in self.free]

    def parameters(self, x: NDArray) -> dict[str, float]:
        return self.fixed | {n: _from_x(n, float(v)) for n, v in zip(self.free, x, strict=True)}

    def coordinates(self, p: Mapping[str, float]) -> NDArray:
        return np.array([_to_x(n, p[n]) for n in self.free])

    def __call__(self, x: NDArray) -> float:
        return self.evaluate(x).cost

    def evaluate(self, x: NDArray) -> Evaluation:
        return self.evaluate_parameters(self.parameters(x))

    def evaluate_parameters(self, p: dict[str, float], k_p: float | None = None) -> Evaluation:
        with np.errstate(all="ignore"):
            try:
                return self._evaluate(p, k_p)
            except _Infeasible as exc:
                return _infeasible(p, exc.reason)
            except (ValueError, ArithmeticError, np.linalg.LinAlgError):
                # a point where an analysis fails (counted in the history as "error")
                return _infeasible(p, "error")

    def _evaluate(self, p: dict[str, float], k_p: float | None) -> Evaluation:
        L = _loop(self.plant, p, 1.0).open_loop(self.omega, 1)
        c, limit = _gain(self.omega, L) if k_p is None else (float(k_p), "given")
        if c <= 0:
            return _infeasible(p, "no gain")
        wb = float(rad_to_hz(crossover(self.omega, c * L)))
        loop = _loop(self.plant, p, c)
        try:
            loop.check_stable()
        except UnstableLoopError:
            return _infeasible(p, "unstable", c, wb, limit)
        n_r = _resets(loop, self.omega_resets)
        share = float(np.mean(n_r > 2))
        if share > 0:
            return _infeasible(p, "resets", c, wb, limit, int(n_r.max()), share)
        try:
            sim = self._simulated(loop)
        except SimulationDivergedError:
            return _infeasible(p, "diverged", c, wb, limit, int(n_r.max()))
        bad = float(np.mean(np.abs(sim - 2.0) > 1e-9))
        if bad > 0:
            return _infeasible(p, "simulated resets", c, wb, limit, int(n_r.max()), 0.0,
                               float(sim.max()), bad)
        return Evaluation(p, c, wb, limit, int(n_r.max()), 0.0, float(sim.max()), "",
                          -hz_to_rad(wb) / _OMEGA_NORM)


    def _simulated(self, loop: ResetLoop) -> NDArray:
        """Resets per period of the sampled loop at the simulated frequencies (the
        multiple_reset notebook's runs, counted without their Fourier analysis)."""
        return measure_resets(loop, self.omega_sim, dt=SAMPLE_TIME, settle=0.15)[1]


def evaluate_design(parameters: Mapping[str, float], plant=None, *, k_p: float | None = None,
                    n_margins: int = 1200, n_resets: int = 40, n_simulated: int = 24
                    ) -> Evaluation:
    """The search's objective at one design: its gain, ``omega_b``, resets and cost.

    Parameters
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units).
    plant : optional
        The plant; default the calibrated stage.
    k_p : float, optional
        A fixed gain [-], > 0; default the largest meeting PM >= 60 deg, GM >= 6 dB and
        ``max |S_er,1| <= 6 dB`` on the grid.
    n_margins : int
        Points of the log grid over 10-5000 Hz for the margins and the gain (>= 100).
    n_resets : int
        Points of the log grid over 20-300 Hz for the predicted resets (>= 2).
    n_simulated : int
        Log-spaced frequencies over 20-300 Hz at which the sampled loop is simulated and
        its resets counted (>= 2).

    Returns
    -------
    Evaluation
        What the optimiser sees at this point (sampled, not refined).

    Raises
    ------
    TypeError, ValueError
        If ``parameters`` is malformed (see :func:`build_loop`), ``k_p`` is not > 0, or a
        grid size is out of range.

    Examples
    --------
    Case 7 with its Table V gain, and with the largest admissible one:

    >>> from resetlab.paper.autodesign import case7_parameters, evaluate_design
    >>> e = evaluate_design(case7_parameters(), k_p=1.2129)
    >>> round(e.omega_b_hz, 1), e.feasible
    (305.9, True)
    >>> e = evaluate_design(case7_parameters())
    >>> round(e.omega_b_hz, 1), e.gain_limit, e.feasible
    (309.9, 's_peak', True)
    """
    p = _check_parameters(parameters)
    k = None if k_p is None else positive_scalar(k_p, "k_p", unit="1")
    n_m = count(n_margins, "n_margins", 100)
    n_r = count(n_resets, "n_resets", 2)
    n_s = count(n_simulated, "n_simulated", 2)
    return _Objective(_plant(plant), n_m, n_r, n_s).evaluate_parameters(p, k)


# -- refined checks -----------------------------------------------------------------------------
def _fine_grid() -> NDArray:
    return hz_to_rad(np.geomspace(*_F_MARGINS_HZ, _N_MARGINS_FINE))


def _refined_s_peak(loop: ResetLoop, omega: NDArray) -> tuple[float, float]:
    """Peak of |S_er,1| [ratio] and where [rad/s]: the grid's, refined in log frequency."""
    s = np.abs(loop.sensitivity(omega, 1))
    k = int(np.argmax(s))
    lo, hi = omega[max(k - 1, 0)], omega[min(k + 1, omega.size - 1)]
    sol = minimize_scalar(lambda x: -abs(loop.sensitivity(np.array([math.exp(x)]), 1)[0]),
                          bounds=(math.log(lo), math.log(hi)), method="bounded",
                          options={"xatol": 1e-9})
    if -sol.fun > s[k]:
        return float(-sol.fun), float(math.exp(sol.x))
    return float(s[k]), float(omega[k])


def _as_loop(loop: object) -> ResetLoop:
    if not isinstance(loop, ResetLoop):
        raise TypeError(f"loop must be a DualLoop (a ResetLoop); got {describe(loop)}")
    return loop


def check_constraints(loop: DualLoop, *, n_margins: int = _N_MARGINS_FINE,
                      n_resets: int = _N_RESETS_FINE) -> ConstraintCheck:
    """Check a loop against the paper's constraints, with refined margins.

    PM >= 60 deg and GM >= 6 dB (:meth:`~resetlab.loop.ResetLoop.margins`, crossings
    refined), ``max |S_er,1| <= 6 dB`` (the grid's peak refined by a bounded scalar
    search), two predicted resets per period over 20-300 Hz (the pseudo-sensitivity
    with :data:`N_HARMONICS` harmonics) and a stable base-linear closed loop. The
    simulated resets are :func:`confirm_by_simulation`'s.

    Parameters
    ----------
    loop : DualLoop
        The loop (any :class:`~resetlab.loop.ResetLoop`).
    n_margins : int
        Points of the log grid over 10-5000 Hz (>= 100).
    n_resets : int
        Points of the log grid over 20-300 Hz for the reset count (>= 2).

    Returns
    -------
    ConstraintCheck

    Raises
    ------
    TypeError
        If ``loop`` is not a DualLoop (or ResetLoop).
    ValueError
        If a grid size is out of range, or ``|L_1|`` does not cross 0 dB on the grid.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.autodesign import check_constraints
    >>> check_constraints(paper_case(7)).ok
    True
    >>> c = check_constraints(paper_case(4))
    >>> c.violated, c.resets_max, round(c.f_multiple_resets_hz[1], 1)
    (('resets',), 6, 59.6)
    """
    loop = _as_loop(loop)
    w = hz_to_rad(np.geomspace(*_F_MARGINS_HZ, count(n_margins, "n_margins", 100)))
    wr = hz_to_rad(np.geomspace(*RESETS_BAND_HZ, count(n_resets, "n_resets", 2)))
    m = loop.margins(w)
    s, ws = _refined_s_peak(loop, w)
    n_r = _resets(loop, wr) if loop.reset is not None else np.full(wr.size, 2)
    multi = rad_to_hz(wr[n_r > 2])
    try:
        loop.check_stable()
        stable = True
    except UnstableLoopError:
        stable = False
    slack = {"pm": float(rad_to_deg(m.phase_margin) - PM_MIN_DEG),
             "gm": float(mag_to_db(m.gain_margin) - GM_MIN_DB),
             "s_peak": float(S_PEAK_MAX_DB - mag_to_db(s)), "resets": float(2 - n_r.max())}
    violated = tuple(k for k, v in slack.items() if v < 0) + (() if stable else ("stability",))
    binding = tuple(k for k, tol in _BINDING.items() if 0 <= slack[k] < tol)
    return ConstraintCheck(float(rad_to_hz(m.omega_b)), float(rad_to_deg(m.phase_margin)),
                           float(mag_to_db(m.gain_margin)), float(mag_to_db(s)),
                           float(rad_to_hz(ws)), int(n_r.max()),
                           (float(multi.min()), float(multi.max())) if multi.size else (),
                           stable, slack, violated, binding)


def _largest_gain(ok: Callable[[float], bool], c: float, step: float, rtol: float,
                  what: str) -> float:
    """The largest gain ``<= c`` with ``ok(gain)``: steps down by ``step``, then bisects."""
    hi = c
    for _ in range(60):
        if ok(c):
            break
        hi, c = c, c * (1.0 - step)
    else:
        raise RuntimeError(f"autodesign: no gain up to {hi!r} meets the {what}")
    lo = c
    while hi > lo and hi / lo > 1.0 + rtol:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def _refined_gain(plant, p: dict[str, float], k_search: float) -> float:
    """The largest gain of ``p`` meeting the refined PM, GM and |S| peak.

    The grid's gain on the fine grid first; the grid's interpolation can overstate GM
    near a sharp mode and miss the |S| peak between samples, so the gain is then lowered
    (2 % steps, then bisection to 1e-7) until the refined values meet their bounds.
    """
    w = _fine_grid()
    c, _ = _gain(w, _loop(plant, p, 1.0).open_loop(w, 1))

    def ok(gain: float) -> bool:
        loop = _loop(plant, p, gain)
        m = loop.margins(w)
        return (m.phase_margin >= _PM_MIN and m.gain_margin >= _GM_MIN
                and _refined_s_peak(loop, w)[0] <= _S_MAX)

    return _largest_gain(ok, c if c > 0 else k_search, 0.02, 1e-7, f"refined margins of {p!r}")


# -- simulation -----------------------------------------------------------------------------------
def _measured_margins(loop: ResetLoop, dt: float) -> tuple[float, float, float, float]:
    """omega_b [Hz], PM [deg], GM [dB] and |S| peak [dB] of the sampled loop, from sine
    responses near the predicted crossings and |S| peak."""
    w = _fine_grid()
    pred = loop.margins(w)
    _, ws = _refined_s_peak(loop, w)
    near = [np.geomspace(c / 1.04, c * 1.04, 9) for c in (pred.omega_b, pred.omega_pc, ws)
            if np.isfinite(c)]
    bridge = ([np.geomspace(pred.omega_b * 1.05, pred.omega_pc / 1.05, 12)]
              if np.isfinite(pred.omega_pc) else [])
    (m,) = measure_responses(loop, np.concatenate(near + bridge), dt=dt, settle=0.15)
    ch = loop_margins(m.omega, m.L)
    near_s = np.abs(np.log(m.omega / ws)) <= math.log(1.05)
    return (float(rad_to_hz(ch.omega_b)), float(rad_to_deg(ch.phase_margin)),
            float(mag_to_db(ch.gain_margin)), float(mag_to_db(np.abs(m.S[near_s]).max())))


def confirm_by_simulation(loop: DualLoop, *, n_frequencies: int = _N_CONFIRM_FREQUENCIES,
                          dt: float = SAMPLE_TIME, margins: bool = True) -> SimulationCheck:
    """The virtual experiment on a design: resets per period over 20-300 Hz, and its margins.

    The loop is discretised at ``dt`` (:mod:`resetlab.sim`) and driven by sines at
    ``n_frequencies`` log-spaced frequencies over 20-300 Hz (the multiple_reset
    notebook's measurement: 0.15 s of transient, then whole periods); the resets per
    period are counted there. With ``margins``, the first harmonics are also measured
    around the predicted crossover, phase crossover and |S| peak (nine points within
    +-4 % of each, and twelve between the first two), and omega_b, PM and GM read off
    them (:func:`resetlab.margins.loop_margins` on the measured ``L = Y_1/E_1``; the GM
    is the one at the predicted critical phase crossover).

    Parameters
    ----------
    loop : DualLoop
        The loop (continuous: discretised here).
    n_frequencies : int
        Measurement frequencies over 20-300 Hz (>= 2).
    dt : float
        Sample time [s], > 0 (the paper's FPGA: 30 us).
    margins : bool
        Also measure omega_b, PM, GM and the |S| peak (nan otherwise).

    Returns
    -------
    SimulationCheck

    Raises
    ------
    TypeError
        If ``loop`` is not a DualLoop (or ResetLoop).
    ValueError
        If ``n_frequencies`` or ``dt`` is out of range.
    resetlab.sim.SimulationDivergedError
        If a run diverges.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.autodesign import confirm_by_simulation
    >>> s = confirm_by_simulation(paper_case(7), n_frequencies=8, margins=False)
    >>> s.two_resets, s.resets_per_period.tolist()
    (True, [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    """
    loop = _as_loop(loop)
    n = count(n_frequencies, "n_frequencies", 2)
    dt = positive_scalar(dt, "dt", unit="s")
    (band,) = measure_responses(loop, hz_to_rad(np.geomspace(*RESETS_BAND_HZ, n)), dt=dt,
                                settle=0.15)
    nr = band.resets_per_period
    measured = _measured_margins(loop, dt) if margins else (math.nan,) * 4
    return SimulationCheck(rad_to_hz(band.omega), nr, bool(np.all(np.abs(nr - 2.0) < 1e-9)),
                           *measured, dt)


def _measured_gain(plant, p: dict[str, float], k_p: float) -> float:
    """The largest gain ``<= k_p`` whose measured PM, GM and |S| peak meet their bounds
    (2 % steps down, then bisection to 0.1 %)."""

    def ok(gain: float) -> bool:
        _, pm, gm, s = _measured_margins(_loop(plant, p, gain), SAMPLE_TIME)
        return pm >= PM_MIN_DEG and gm >= GM_MIN_DB and s <= S_PEAK_MAX_DB

    return _largest_gain(ok, k_p, 0.02, 1e-3, f"measured margins of {p!r}")


# -- the search ---------------------------------------------------------------------------------
class _Recorder:
    """DE's ``workers``: evaluates a generation through ``map`` and keeps every Evaluation.

    DE calls it as ``workers(func, population)``, ``func`` its wrapper of the objective
    (``func(x) = objective(x)``); the recorder maps the objective's ``evaluate`` instead,
    the same computation, so that the history holds what each point gave, and returns
    the costs to DE.
    """

    def __init__(self, objective: _Objective, map_: Callable) -> None:
        self.objective, self.map = objective, map_
        self.records: list[Evaluation] = []

    def __call__(self, func: Callable, population) -> list[float]:
        xs = [np.asarray(x, dtype=float) for x in population]
        evs = list(self.map(self.objective.evaluate, xs))
        if len(evs) != len(xs) or not all(isinstance(e, Evaluation) for e in evs):
            raise TypeError(f"map must return one result per item, in order (as the builtin "
                            f"map does); got {len(evs)} results for {len(xs)} items")
        self.records.extend(evs)
        return [float(e.cost) for e in evs]


def _distinct(records: list[Evaluation], n: int) -> list[Evaluation]:
    """The best ``n`` feasible evaluations at least :data:`DISTINCT` apart (Chebyshev)."""
    chosen: list[Evaluation] = []
    units: list[NDArray] = []
    for e in sorted((e for e in records if e.feasible), key=lambda e: e.cost):
        u = _unit(e.parameters)
        if all(np.max(np.abs(u - v)) >= DISTINCT for v in units):
            chosen.append(e)
            units.append(u)
            if len(chosen) == n:
                break
    return chosen


def _candidate(plant, e: Evaluation, confirm: str) -> Candidate:
    """Refine and simulate one evaluation of the search."""
    p = dict(e.parameters)
    k_pred = _refined_gain(plant, p, e.k_p)
    k_p = k_pred
    loop = _loop(plant, p, k_p)
    check = check_constraints(loop)
    sim = confirm_by_simulation(loop) if check.ok else None
    if confirm == "margins" and sim is not None and sim.two_resets and not sim.margins_ok:
        k_p = _measured_gain(plant, p, k_p)
        loop = _loop(plant, p, k_p)
        check = check_constraints(loop)
        sim = confirm_by_simulation(loop) if check.ok else None
    return Candidate(p, k_p, loop, check, sim, float(e.omega_b_hz), k_pred)


def _passes(c: Candidate, confirm: str) -> bool:
    return c.margins_confirmed if confirm == "margins" else c.confirmed


def _confirmed(plant, records: list[Evaluation], n: int, confirm: str
               ) -> list[Candidate]:
    """Refined and simulated candidates, the best passing one first.

    The distinct candidates are taken in the search's order until ``n`` pass (or ``4 n``
    were tried); the best passing one (largest refined omega_b) leads, the others follow
    in the search's order.
    """
    tried: list[Candidate] = []
    for e in _distinct(records, 4 * n):
        tried.append(_candidate(plant, e, confirm))
        if sum(_passes(c, confirm) for c in tried) == n:
            break
    passing = [c for c in tried if _passes(c, confirm)]
    if not passing:
        raise RuntimeError("design_case8: no candidate passed the refined check and the "
                           "simulation: " + "; ".join(
                               f"{c.search_omega_b_hz:.1f} Hz: violated {c.check.violated}, "
                               f"simulated resets max "
                               f"{c.simulation.resets_max if c.simulation else 'not run'}"
                               for c in tried))
    best = max(passing, key=lambda c: c.check.omega_b_hz)
    return [best] + [c for c in tried if c is not best]


def _history_summary(records: list[Evaluation]) -> tuple[int, dict, dict]:
    rejected: dict[str, int] = {}
    best: dict[str, float] = {}
    for e in records:
        if e.feasible:
            continue
        rejected[e.reason] = rejected.get(e.reason, 0) + 1
        if math.isfinite(e.omega_b_hz):
            best[e.reason] = max(best.get(e.reason, 0.0), float(e.omega_b_hz))
    return sum(e.feasible for e in records), rejected, best


def _local_scan(objective: _Objective, p: dict[str, float]) -> dict:
    """``reason -> (omega_b_hz, parameter, step)``: the winner's best neighbour with a larger
    search-grid omega_b, by the check that rejected it (or ``"feasible"``)."""
    e0 = objective.evaluate_parameters(p)
    u0 = _unit(p)
    found: dict[str, tuple[float, str, float]] = {}
    for i, name in enumerate(_NAMES):
        lo, hi = (_to_x(name, b) for b in SEARCH_SPACE[name][:2])
        for step in _SCAN_STEPS:
            u = min(1.0, max(0.0, u0[i] + step))
            if u == u0[i]:
                continue
            e = objective.evaluate_parameters(p | {name: _from_x(name, lo + u * (hi - lo))})
            if not (math.isfinite(e.omega_b_hz) and e.omega_b_hz > e0.omega_b_hz):
                continue
            key = e.reason or "feasible"
            if e.omega_b_hz > found.get(key, (0.0,))[0]:
                found[key] = (float(e.omega_b_hz), name, step)
    return found


def _compass(objective: _Objective, recorder: _Recorder, x0: NDArray, max_evaluations: int
             ) -> tuple[NDArray, int]:
    """Compass search from ``x0`` (DE's coordinates) in the normalised box: each iteration
    evaluates the ``2 n`` points one step along each axis through the recorder (so through
    ``map``), moves to the best one if it lowers the cost, else halves the step, from
    :data:`_POLISH_STEPS`' first to its last. Returns the best point and the evaluations."""
    lo, hi = (np.array(b) for b in zip(*objective.bounds(), strict=True))
    u = (np.asarray(x0, dtype=float) - lo) / (hi - lo)
    best = recorder(None, [lo + u * (hi - lo)])[0]
    step, used = _POLISH_STEPS[0], 1
    while step >= _POLISH_STEPS[1] * (1 - 1e-9) and used < max_evaluations:
        trial = [np.clip(u + sign * step * np.eye(u.size)[i], 0.0, 1.0)
                 for i in range(u.size) for sign in (1.0, -1.0)]
        trial = [t for t in trial if np.any(t != u)][:max_evaluations - used]
        costs = recorder(None, [lo + t * (hi - lo) for t in trial])
        used += len(trial)
        k = int(np.argmin(costs))
        if costs[k] < best:
            u, best = trial[k], costs[k]
        else:
            step /= 2.0
    return lo + u * (hi - lo), used


def omega_b_of_cost(cost: float) -> float:
    """The crossover [Hz] of a feasible point from its cost; nan for an infeasible one.

    A feasible point's cost is the objective's ``-omega_b/(2 pi 1000 rad/s)`` (< 0); an
    infeasible one's is >= 0.

    Parameters
    ----------
    cost : float
        A cost of the search (:attr:`Evaluation.cost`, an entry of
        :attr:`OptimisationHistory.best_cost`).

    Returns
    -------
    float
        omega_b [Hz], or nan.

    Examples
    --------
    >>> from resetlab.paper.autodesign import omega_b_of_cost
    >>> round(omega_b_of_cost(-0.4094), 6), omega_b_of_cost(1.5)
    (409.4, nan)
    """
    cost = float(cost)
    return float(rad_to_hz(-cost * _OMEGA_NORM)) if cost < 0 else math.nan


def _check_budget_map(budget, map_) -> None:
    if not isinstance(budget, str) or budget not in BUDGETS:
        raise ValueError(f"budget must be one of {sorted(BUDGETS)}; got {describe(budget)}")
    if not callable(map_):
        raise TypeError(f"map must be a map-like callable map(function, items); got "
                        f"{describe(map_)}")


def _check_call(budget, seed, map_, confirm) -> None:
    _check_budget_map(budget, map_)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0; got {describe(seed)}")
    if confirm not in ("resets", "margins"):
        raise ValueError(f"confirm must be 'resets' or 'margins'; got {describe(confirm)}")


def design_case8(plant=None, *, budget: str = "full", seed: int = 0, map: Callable = map,
                 confirm: str = "resets") -> AutoDesign:
    """Case 8: the CgLp + shaping-filter design of largest omega_b under the paper's constraints.

    Differential evolution over :data:`SEARCH_SPACE` (the CgLp, the shaping filter, the
    first notch; ``k_p`` the largest admissible gain at each point), maximising
    ``omega_b`` under PM >= 60 deg, GM >= 6 dB, ``max |S_er,1| <= 6 dB`` and two resets
    per period over 20-300 Hz (predicted and simulated); then the best distinct points
    refined, confirmed by simulation, and the winner's neighbourhood scanned for what
    binds (see the module docstring).

    Parameters
    ----------
    plant : optional
        The plant; default the calibrated stage (:func:`resetlab.paper.load_stage`).
    budget : {"full", "quick"}
        :data:`BUDGETS`: "full" (population 8 x 11, up to 60 generations: minutes on one
        core) or "quick" (population 3 x 11, 3 generations, coarser grids: seconds).
    seed : int
        DE's seed (>= 0); the same seed gives the same design, whatever ``map``.
    map : callable
        Map-like ``map(function, items)`` evaluating a generation, returning the results
        in order: the builtin by default; a Dask sweep to spread it, e.g.
        ``lambda f, xs: resetlab.sweep.sweep(f, list(xs), client=client)``.
    confirm : {"resets", "margins"}
        What the simulation must confirm: two resets per period everywhere over 20-300 Hz
        ("resets"), or also the measured PM, GM and |S| peak, the gain lowered until
        they hold ("margins").

    Returns
    -------
    AutoDesign
        The winner, its runner-ups and the search's history.

    Raises
    ------
    TypeError, ValueError
        If ``budget``, ``seed``, ``map``, ``confirm`` or ``plant`` is not valid.
    RuntimeError
        If no candidate passes the refined check and the simulation.

    Examples
    --------
    >>> from resetlab.paper.autodesign import design_case8
    >>> d = design_case8(budget="quick")  # doctest: +SKIP
    >>> d.check.ok and d.simulation.two_resets  # doctest: +SKIP
    True
    """
    _check_call(budget, seed, map, confirm)
    b = BUDGETS[budget]
    t0 = time.perf_counter()
    plant = _plant(plant)
    objective = _Objective(plant, b["n_margins"], b["n_resets"], b["n_simulated"])
    recorder = _Recorder(objective, map)
    best_cost: list[float] = []

    def on_generation(intermediate_result) -> None:
        best_cost.append(float(intermediate_result.fun))

    with np.errstate(all="ignore"):
        res = differential_evolution(objective, objective.bounds(), seed=int(seed),
                                     popsize=b["popsize"], maxiter=b["maxiter"],
                                     x0=objective.coordinates(case7_parameters()),
                                     updating="deferred", workers=recorder, polish=False,
                                     callback=on_generation)
    _, polished = _compass(objective, recorder, res.x, b["polish_evaluations"])
    wb_de = max((e.omega_b_hz for e in recorder.records[:res.nfev] if e.feasible), default=0.0)
    wb_all = max((e.omega_b_hz for e in recorder.records if e.feasible), default=0.0)
    t_search = time.perf_counter() - t0
    tried = _confirmed(plant, recorder.records, b["n_confirm"], confirm)
    scan = _local_scan(objective, tried[0].parameters)
    feasible, rejected, best_rejected = _history_summary(recorder.records)
    history = OptimisationHistory(budget, int(seed), b["popsize"], b["maxiter"],
                                  len(recorder.records), int(res.nit), t_search,
                                  time.perf_counter() - t0, feasible, rejected, tuple(best_cost),
                                  best_rejected, polished, float(wb_all - wb_de), len(tried),
                                  str(res.message))
    return _auto_design(tried[0], tuple(tried[1:]), history, scan, confirm)


def _auto_design(c: Candidate, others: tuple[Candidate, ...], history: OptimisationHistory,
                 scan: dict, confirm: str) -> AutoDesign:
    p = c.parameters
    binding = c.check.binding
    if confirm == "margins" and c.k_p < c.k_p_predicted:
        s = c.simulation
        slack = {"measured pm": s.pm_deg - PM_MIN_DEG, "measured gm": s.gm_db - GM_MIN_DB,
                 "measured s_peak": S_PEAK_MAX_DB - s.s_peak_db}
        binding += (min(slack, key=slack.get),)
    binding += tuple(sorted(k for k in scan if k != "feasible"))
    u = _unit(p)
    at_bounds = tuple(n for n, v in zip(_NAMES, u, strict=True) if v < 0.005 or v > 0.995)
    margins = c.loop.margins(_fine_grid())
    text = (f"Designed by resetlab.paper.autodesign.design_case8: omega_b "
            f"{rad_to_hz(margins.omega_b):.1f} Hz predicted under PM >= 60 deg, GM >= 6 dB, "
            f"peak |S_er,1| <= 6 dB and two resets per period over 20-300 Hz.")
    return AutoDesign(
        dict(p), c.k_p, design_spec(p, c.k_p, "Case 8", text), loop=c.loop, margins=margins,
        s_peak_db=c.check.s_peak_db,
        resets_max=c.check.resets_max, binding=binding, at_bounds=at_bounds, local_scan=scan,
        check=c.check, simulation=c.simulation, runner_ups=others, history=history)


# -- baselines ------------------------------------------------------------------------------------
def case7_constrained(plant=None, *, budget: str = "full", map: Callable = map
                      ) -> tuple[dict[str, float], float]:
    """Case 7 with ``k_p`` and ``N_1`` retuned under all of :func:`design_case8`'s constraints.

    The like-for-like baseline of Case 8.

    The same freedom as the paper's tuning (``k_p`` the largest admissible gain, ``N_1``
    in tune_case's box), the CgLp and shaping filter of Case 7 kept: the compass search of
    :func:`design_case8`'s polish over the notch from Table V, on the budget's grids, then
    the gain refined (:func:`resetlab.paper.autodesign.check_constraints`' grids).

    Parameters
    ----------
    plant : optional
        The plant; default the calibrated stage.
    budget : {"full", "quick"}
        :data:`BUDGETS` (its grids and ``constrained_evaluations``).
    map : callable
        Map-like ``map(function, items)`` for the evaluations (the result does not depend
        on it).

    Returns
    -------
    (dict, float)
        The searched parameters (:data:`SEARCH_SPACE` names) and ``k_p``.

    Raises
    ------
    TypeError, ValueError
        If ``plant``, ``budget`` or ``map`` is not valid.
    """
    _check_budget_map(budget, map)
    plant = _plant(plant)
    p7 = case7_parameters()
    b = BUDGETS[budget]
    obj = _Objective(plant, b["n_margins"], b["n_resets"], b["n_simulated"], free=_NOTCH,
                     fixed=p7)
    x, _ = _compass(obj, _Recorder(obj, map), obj.coordinates(p7), b["constrained_evaluations"])
    p = obj.parameters(x)
    return p, _refined_gain(plant, p, 1.0)


def case7_baselines(plant=None, *, simulate: bool = True,
                    constrained: tuple[Mapping[str, float], float] | None = None
                    ) -> dict[str, Baseline]:
    """Case 7's omega_b on the same model, three ways, with the constraints checked.

    - ``"table_v"``: the paper's Case 7 (Table V's ``k_p`` and notch);
    - ``"tuned"``: :func:`resetlab.paper.tuning.tune_case` (the open_loop notebook's
      Table III procedure: ``k_p`` and ``N_1`` for the largest omega_b at PM >= 60 deg and
      GM >= 6 dB, on its grid of 1500 points over 10-5000 Hz), which does not bound |S|;
    - ``"constrained"``: :func:`case7_constrained`, the like-for-like baseline of Case 8.

    Parameters
    ----------
    plant : optional
        The plant; default the calibrated stage.
    simulate : bool
        Run :func:`confirm_by_simulation` on each (seconds).
    constrained : (dict, float), optional
        The constrained baseline's searched parameters and ``k_p`` as
        :func:`case7_constrained` gives them (``make design`` records them); default:
        computed here (a search of about a minute).

    Returns
    -------
    dict
        ``name -> Baseline``.

    Raises
    ------
    TypeError
        If ``plant`` is not a plant.
    """
    plant = _plant(plant)
    p7 = case7_parameters()
    out: dict[str, Baseline] = {}

    def add(name: str, text: str, p: dict, k_p: float) -> None:
        loop = _loop(plant, p, k_p)
        out[name] = Baseline(name, text, p, k_p, loop, check_constraints(loop),
                             confirm_by_simulation(loop) if simulate else None)

    add("table_v", "the paper's Case 7: Tables II, IV and V", p7, _case7().tracking.k_p)
    tuned = tune_case(7, plant, hz_to_rad(np.geomspace(10.0, 5000.0, 1500)))
    n1 = tuned.tracking.notches[0]
    add("tuned", "tune_case(7): k_p and N_1 at PM >= 60 deg, GM >= 6 dB (|S| not bounded)",
        p7 | {"f_N1_hz": n1.f_hz, "Q_11": n1.q_num, "Q_12": n1.q_den}, tuned.tracking.k_p)
    p, k_p = case7_constrained(plant) if constrained is None else constrained
    add("constrained", "k_p and N_1 under all of design_case8's constraints (CgLp and "
        "shaping filter of Case 7)", _check_parameters(p), positive_scalar(k_p, "k_p", unit="1"))
    return out


def result_rows(check: ConstraintCheck, simulation: SimulationCheck,
                baselines: Mapping[str, Baseline], confirm: str) -> list:
    """The ``design`` notebook's results: Case 8's margins, its gain over Case 7, its targets.

    Case 8's margins predicted and measured, its gain in omega_b over Case 7, and the three
    targets of the design as verdicts.

    The targets: omega_b at least 10 % above Case 7's (Table V controller) on the same model;
    every constraint met with refined margins; confirmed in the virtual experiment (two resets
    per period over 20-300 Hz and, with ``confirm="margins"``, the measured PM, GM and |S|
    peak within their bounds).

    Parameters
    ----------
    check : ConstraintCheck
        :func:`check_constraints` on Case 8's loop.
    simulation : SimulationCheck
        :func:`confirm_by_simulation` on Case 8's loop.
    baselines : mapping
        :func:`case7_baselines` on the same plant (``"table_v"`` and ``"constrained"`` used).
    confirm : {"resets", "margins"}
        What ``design`` was asked to confirm in simulation.

    Returns
    -------
    list of resetlab.paper.results.ResultRow
    """
    c, sim = check, simulation
    gain = {k: 100 * (c.omega_b_hz / baselines[k].omega_b_hz - 1)
            for k in ("table_v", "constrained")}
    note = f"Case 7 (Table V) {baselines['table_v'].omega_b_hz:.1f} Hz on the same model"
    confirmed = sim.two_resets and (confirm != "margins" or sim.margins_ok)
    return [
        result("design", 8, "omega_b", c.omega_b_hz, "Hz", "predicted, refined"),
        result("design", 8, "pm", c.pm_deg, "deg", "predicted, refined"),
        result("design", 8, "gm", c.gm_db, "dB", "predicted, refined"),
        result("design", 8, "s_peak", c.s_peak_db, "dB", f"at {c.f_s_peak_hz:.0f} Hz"),
        result("design", 8, "measured_omega_b", sim.omega_b_hz, "Hz", "virtual experiment"),
        result("design", 8, "measured_pm", sim.pm_deg, "deg", "virtual experiment"),
        result("design", 8, "measured_gm", sim.gm_db, "dB", "virtual experiment"),
        result("design", 8, "measured_s_peak", sim.s_peak_db, "dB", "virtual experiment"),
        result("design", 8, "gain_over_case7_table_v", gain["table_v"], "1", note + " [%]"),
        result("design", 8, "gain_over_case7_constrained", gain["constrained"], "1",
               "Case 7's k_p and N_1 retuned under the same constraints [%]"),
        claim("omega_b_at_least_10_percent_above_case7", gain["table_v"] >= 10.0,
              f"{c.omega_b_hz:.1f} Hz, {gain['table_v']:+.1f} % over {note}", case=8),
        claim("constraints_met_predicted", c.ok,
              f"PM {c.pm_deg:.2f} deg, GM {c.gm_db:.2f} dB, |S| {c.s_peak_db:.2f} dB, "
              f"{c.resets_max} resets per period at most", case=8),
        claim("confirmed_in_simulation", confirmed,
              f"two resets per period at {sim.f_hz.size} frequencies: {sim.two_resets}; "
              f"measured PM {sim.pm_deg:.2f} deg, GM {sim.gm_db:.2f} dB, |S| "
              f"{sim.s_peak_db:.2f} dB", case=8)]
