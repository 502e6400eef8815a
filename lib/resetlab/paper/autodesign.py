"""Case 8: the best CgLp + shaping-filter design under the paper's own constraints.

The paper's Case 7 (Table II's 20 deg CgLp, Table IV's shaping filter, Table V's
tracking controller) was tuned by hand. This module searches the same structure
(the dual loop of Sec. III with the NRC damping loop, the integrator corner, the
second notch and the low-pass filter held at Case 7's values) for the largest
open-loop crossover ``omega_b`` (Eq. 12) under the paper's constraints
(:mod:`resetlab.paper.constraints`: PM >= 60 deg, GM >= 6 dB, peak |S_er,1| <= 6 dB, two
resets per period from 20 to 300 Hz, predicted and simulated, a stable base-linear loop)
and a stable shaping filter. What is searched, and the controller each point is, is
:mod:`resetlab.paper.design_space`'s. ``k_p`` is not searched: at each point it is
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
multiple resets with :data:`~resetlab.paper.constraints.N_HARMONICS` odd harmonics (fewer
harmonics miss more of the multiple resets that simulation shows on the paper's Cases 4
and 5, and even 31 miss some),
and a search on the prediction alone finds designs that meet every predicted constraint and
reset four to six times per period in simulation. So each point that passes the prediction
is simulated too (the sampled 30 us loop of :mod:`resetlab.sim` at :data:`BUDGETS`'
``n_simulated`` log-spaced frequencies over 20-300 Hz), and its resets counted. A point with a
block above the Nyquist frequency is simulated as it would run sampled, distorted as Tustin
distorts it, without a :class:`~resetlab.warnings.SamplingWarning`
(:func:`resetlab.sim.sampling_unchecked`): the count is of the sampled loop, which is what the
warning is about, and a search would print one for each such point it meets
(:func:`resetlab.discretise` of the design's loop still warns).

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
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import differential_evolution

from .._validate import count, describe, positive_scalar
from ..experiment import measure_resets
from ..loop import DualLoop, ResetLoop, UnstableLoopError
from ..margins import LoopMargins, crossover, max_gain_with_s_peak
from ..sim import SimulationDivergedError, sampling_unchecked
from ..units import hz_to_rad, mag_to_db, rad_to_deg, rad_to_hz
from .cases import SAMPLE_TIME, paper_spec
from .constraints import (
    F_MARGINS_HZ,
    GM_MIN,
    GM_MIN_DB,
    PM_MIN,
    PM_MIN_DEG,
    RESETS_BAND_HZ,
    S_PEAK_MAX,
    S_PEAK_MAX_DB,
    ConstraintCheck,
    SimulationCheck,
    check_constraints,
    confirm_by_simulation,
    fine_grid,
    measured_margins,
    predicted_resets,
    refined_s_peak,
)
from .design_space import (
    NOTCH_1_PARAMETERS,
    PARAMETER_NAMES,
    SEARCH_SPACE,
    Infeasible,
    case7_parameters,
    check_parameters,
    design_loop,
    design_spec,
    plant_or_stage,
)
from .results import claim, result
from .spec import ControllerSpec
from .tuning import tune_case

__all__ = [
    "DISTINCT",
    "BUDGETS",
    "PENALTIES",
    "Evaluation",
    "Candidate",
    "OptimisationHistory",
    "AutoDesign",
    "Baseline",
    "evaluate_design",
    "measured_gain",
    "result_rows",
    "design_case8",
    "omega_b_of_cost",
    "case7_constrained",
    "case7_baselines",
]

#: Smallest Chebyshev distance, in the search box normalised to [0, 1], between two
#: designs counted as distinct (a tenth of the range of at least one parameter).
DISTINCT = 0.1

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

_OMEGA_NORM = hz_to_rad(1000.0)  # the cost's scale [rad/s]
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
        ``make design`` writes; its ``loop()`` is ``loop``, bit for bit.
    loop : DualLoop
        The loop, checked stable.
    margins : LoopMargins
        ``loop.margins`` on the fine grid (refined).
    s_peak_db : float
        Peak of ``|S_er,1|`` [dB] (refined).
    resets_max : int
        Largest predicted resets per period over 20-300 Hz
        (:data:`~resetlab.paper.constraints.N_HARMONICS`).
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


# -- the gain and the objective -----------------------------------------------------------------
def _gain(omega: NDArray, L: NDArray) -> tuple[float, str]:
    """The largest gain of the unit loop ``L`` meeting PM, GM and the |S| peak on the grid,
    and which constraint stops it (0, "" if none)."""
    return max_gain_with_s_peak(omega, L, PM_MIN, GM_MIN, S_PEAK_MAX)


def _to_x(name: str, value: float) -> float:
    return math.log(value) if SEARCH_SPACE[name][2] == "log" else float(value)


def _from_x(name: str, x: float) -> float:
    return math.exp(x) if SEARCH_SPACE[name][2] == "log" else float(x)


def _unit(p: Mapping[str, float], names: tuple[str, ...] = PARAMETER_NAMES) -> NDArray:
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
                 free: tuple[str, ...] = PARAMETER_NAMES,
                 fixed: dict[str, float] | None = None) -> None:
        self.plant = plant
        self.omega = hz_to_rad(np.geomspace(*F_MARGINS_HZ, n_margins))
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
        with np.errstate(all="ignore"), sampling_unchecked():  # the module docstring says why
            try:
                return self._evaluate(p, k_p)
            except Infeasible as exc:
                return _infeasible(p, exc.reason)
            except (ValueError, ArithmeticError, np.linalg.LinAlgError):
                # a point where an analysis fails (counted in the history as "error")
                return _infeasible(p, "error")

    def _evaluate(self, p: dict[str, float], k_p: float | None) -> Evaluation:
        L = design_loop(self.plant, p, 1.0).open_loop(self.omega, 1)
        c, limit = _gain(self.omega, L) if k_p is None else (float(k_p), "given")
        if c <= 0:
            return _infeasible(p, "no gain")
        wb = float(rad_to_hz(crossover(self.omega, c * L)))
        loop = design_loop(self.plant, p, c)
        try:
            loop.check_stable()
        except UnstableLoopError:
            return _infeasible(p, "unstable", c, wb, limit)
        n_r = predicted_resets(loop, self.omega_resets)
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
        What the optimiser sees at this point (sampled, not refined). A block above the
        Nyquist frequency is simulated sampled without a
        :class:`~resetlab.warnings.SamplingWarning`, as in the search (module docstring).

    Raises
    ------
    TypeError, ValueError
        If ``parameters`` is malformed (see :func:`~resetlab.paper.design_space.build_loop`),
        ``k_p`` is not > 0, or a grid size is out of range.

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
    p = check_parameters(parameters)
    k = None if k_p is None else positive_scalar(k_p, "k_p", unit="1")
    n_m = count(n_margins, "n_margins", 100)
    n_r = count(n_resets, "n_resets", 2)
    n_s = count(n_simulated, "n_simulated", 2)
    return _Objective(plant_or_stage(plant), n_m, n_r, n_s).evaluate_parameters(p, k)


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
    w = fine_grid()
    c, _ = _gain(w, design_loop(plant, p, 1.0).open_loop(w, 1))

    def ok(gain: float) -> bool:
        loop = design_loop(plant, p, gain)
        m = loop.margins(w)
        return (m.phase_margin >= PM_MIN and m.gain_margin >= GM_MIN
                and refined_s_peak(loop, w)[0] <= S_PEAK_MAX)

    return _largest_gain(ok, c if c > 0 else k_search, 0.02, 1e-7, f"refined margins of {p!r}")


def measured_gain(parameters: Mapping[str, float], k_p: float, plant=None) -> float:
    """The largest gain ``<= k_p`` whose measured PM, GM and |S| peak meet their bounds.

    The design's loop at each gain is measured as in the virtual experiment
    (:func:`~resetlab.paper.constraints.measured_margins`: sine responses of the sampled loop
    near the predicted crossings); the gain goes down in 2 % steps until PM >= 60 deg, GM >= 6
    dB and the |S| peak <= 6 dB hold, then up again by bisection to 0.1 %. Measured so, the PM
    is not always monotonic in the gain: the result is a gain that holds, not always the
    largest.

    Parameters
    ----------
    parameters : dict
        The design's parameters (:func:`~resetlab.paper.design_space.check_parameters`).
    k_p : float
        The gain to start from [-], > 0.
    plant : optional
        The plant; default the calibrated stage.

    Returns
    -------
    float
        The gain [-].

    Raises
    ------
    TypeError, ValueError
        If ``parameters`` is malformed or ``k_p`` is not > 0.
    RuntimeError
        If no gain within 60 steps of 2 % down meets the measured bounds.
    """
    p = check_parameters(parameters)
    return _measured_gain(plant_or_stage(plant), p, positive_scalar(k_p, "k_p", unit="1"))


def _measured_gain(plant, p: dict[str, float], k_p: float) -> float:
    """:func:`measured_gain` on checked arguments."""

    def ok(gain: float) -> bool:
        _, pm, gm, s = measured_margins(design_loop(plant, p, gain), SAMPLE_TIME)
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
    loop = design_loop(plant, p, k_p)
    check = check_constraints(loop)
    sim = confirm_by_simulation(loop) if check.ok else None
    if confirm == "margins" and sim is not None and sim.two_resets and not sim.margins_ok:
        k_p = _measured_gain(plant, p, k_p)
        loop = design_loop(plant, p, k_p)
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
    for i, name in enumerate(PARAMETER_NAMES):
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
        A cost of the search (``Evaluation.cost``, an entry of
        ``OptimisationHistory.best_cost``).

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
    plant = plant_or_stage(plant)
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
    at_bounds = tuple(n for n, v in zip(PARAMETER_NAMES, u, strict=True) if v < 0.005 or v > 0.995)
    margins = c.loop.margins(fine_grid())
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
    the gain refined (:func:`resetlab.paper.constraints.check_constraints`' grids).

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
    plant = plant_or_stage(plant)
    p7 = case7_parameters()
    b = BUDGETS[budget]
    obj = _Objective(plant, b["n_margins"], b["n_resets"], b["n_simulated"],
                     free=NOTCH_1_PARAMETERS, fixed=p7)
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
    plant = plant_or_stage(plant)
    p7 = case7_parameters()
    out: dict[str, Baseline] = {}

    def add(name: str, text: str, p: dict, k_p: float) -> None:
        loop = design_loop(plant, p, k_p)
        out[name] = Baseline(name, text, p, k_p, loop, check_constraints(loop),
                             confirm_by_simulation(loop) if simulate else None)

    add("table_v", "the paper's Case 7: Tables II, IV and V", p7, paper_spec(7).tracking.k_p)
    tuned = tune_case(7, plant, hz_to_rad(np.geomspace(10.0, 5000.0, 1500)))
    n1 = tuned.tracking.notches[0]
    add("tuned", "tune_case(7): k_p and N_1 at PM >= 60 deg, GM >= 6 dB (|S| not bounded)",
        p7 | {"f_N1_hz": n1.f_hz, "Q_11": n1.q_num, "Q_12": n1.q_den}, tuned.tracking.k_p)
    p, k_p = case7_constrained(plant) if constrained is None else constrained
    add("constrained", "k_p and N_1 under all of design_case8's constraints (CgLp and "
        "shaping filter of Case 7)", check_parameters(p), positive_scalar(k_p, "k_p", unit="1"))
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
