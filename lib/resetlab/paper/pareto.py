"""Case 9: the controller family designed for tracking and robustness, the trade-off as a front.

:mod:`resetlab.paper.autodesign` maximises one number, ``omega_b``. What a nanopositioning
engineer designs for is the tracking error, on a stage that is not exactly the model. This
module searches the same family (:mod:`resetlab.paper.design_space`: the CgLp, the shaping
filter and the first notch, around Case 7's damping loop, integrator, second notch and
low-pass) and the gain, under the same constraints, for four objectives at once
(:data:`OBJECTIVES`, each measured by the scorecard's own recipe):

- ``tracking_ratio``: the worst, over Table VII's frequencies from 5 to 300 Hz
  (:data:`TRACKING_HZ`; 1 Hz is the sensor noise's), of the design's RMS tracking error on the
  virtual stage (:func:`resetlab.paper.scorecard.tracking_stage`, the tracking notebook's
  model and calibration) over the best of the paper's Cases 1-7 at that frequency. Worst
  case rather than summed, and against the best paper case rather than Case 1 alone, so that
  ``tracking_ratio < 1`` says exactly that the design tracks better than every paper case at
  every one of these frequencies (its ratio to Case 1 is kept too);
- ``worst_gm_db`` and ``worst_pm_deg``: the smallest GM and PM over the scorecard's plant
  grid (:func:`resetlab.paper.scorecard.robustness`: first resonance +-10 %, delay +-20 %,
  gain +-20 %; :data:`BUDGETS`' ``grid_points`` per parameter), maximised;
- ``omega_b_hz``: the open-loop crossover (:func:`resetlab.paper.measures.margins`),
  maximised.

**Decision variables**: the parameters of :data:`~resetlab.paper.design_space.SEARCH_SPACE`
and the integrator corner ``f_i_hz`` of :data:`~resetlab.paper.design_space.OPTIONAL_SPACE`
(log coordinates where they say so), and ``gain_ratio`` (:data:`GAIN_RATIO`): ``k_p`` is that
share of the largest gain meeting PM, GM and the |S| peak on the search's grid (the gain
rule of :mod:`~resetlab.paper.autodesign`). A lower gain trades tracking for margins, the
trade-off this search is about; the integrator corner, which Case 8's search holds at Case 7's
15 Hz, sets the errors at the low Table VII frequencies (a higher corner lowers them and costs
phase at the crossover, so PM and the higher frequencies' errors).

**Constraints** are Case 8's (:mod:`resetlab.paper.constraints`: PM >= 60 deg, GM >= 6 dB,
peak |S_er,1| <= 6 dB on the nominal plant, checked again at the lowered gain; two resets per
period from 20 to 300 Hz, predicted and simulated; a stable base-linear loop), evaluated by
:class:`~resetlab.paper.autodesign`'s objective, and a base-linear loop stable on every plant
of the grid. Their violation is one number: Case 8's penalty (``1 + offset + share``) where a
nominal constraint fails, else the share of unstable plants of the grid; 0 when feasible.

**The optimiser** is NSGA-II from pymoo (:func:`nsga2`; the ``design`` extra), a maintained
implementation of the standard multi-objective evolutionary algorithm with Deb's
constrained domination: a feasible point dominates every infeasible one, and infeasible ones
are ranked by their violation, which is how Case 8's penalty is read. It is driven by ask
and tell, so that each generation's evaluations go through a ``map`` (the builtin, or a Dask
sweep: :func:`resetlab.sweep.executor`), and seeded: the same generations, hence the same
front, whatever the map. The first population is a Latin hypercube sample of the box
(scipy's :class:`~scipy.stats.qmc.LatinHypercube`, seeded), its first members Case 7 at its
Table V gain's ratio and the known designs given (``make design``: Case 8 and Case 7 retuned
under the constraints).

**The front** is the non-dominated set of every feasible evaluation of the search (not only
the last population's). **Case 9** (:func:`pick_case9`) is, among the front's designs whose
worst GM over the grid is no worse than Case 7's and at least :data:`GM_WORST_MIN_DB`, the one
with the lowest ``tracking_ratio`` that the virtual experiment confirms. Its worst PM is not
bounded by Case 7's: Case 7 has the largest worst PM of the paper's cases, and holding it as
well costs tracking (the ``design`` notebook gives the front's numbers; ``hold_pm=True`` picks
that design). Confirmed means
:func:`~resetlab.paper.constraints.confirm_by_simulation`: two resets per period at 40
frequencies over 20-300 Hz, and the measured PM, GM and |S| peak within bounds; the candidates
are tried in order of ``tracking_ratio``, up to ``n_confirm``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._extras import require
from .._validate import count, describe
from ..loop import ResetLoop, UnstableLoopError
from ..margins import loop_margins, max_gain_with_s_peak
from ..sim import SimulationDivergedError, discretise, sampling_unchecked
from ..units import hz_to_rad, rad_to_hz
from .autodesign import PENALTIES, evaluate_design, measured_gain
from .cases import SAMPLE_TIME, paper_case, paper_spec
from .constraints import (
    F_MARGINS_HZ,
    GM_MIN,
    PM_MIN,
    S_PEAK_MAX,
    SimulationCheck,
    check_constraints,
    confirm_by_simulation,
)
from .design_space import (
    OPTIONAL_SPACE,
    SEARCH_SPACE,
    Infeasible,
    case7_parameters,
    design_loop,
    design_spec,
    plant_or_stage,
)
from .measures import margins
from .results import claim, result
from .scorecard import robustness, tracking_stage
from .virtual_stage import TABLE_VII_HZ

__all__ = [
    "OBJECTIVES",
    "TRACKING_HZ",
    "GAIN_RATIO",
    "GM_WORST_MIN_DB",
    "BUDGETS",
    "Objectives",
    "FrontPoint",
    "Front",
    "nsga2",
    "non_dominated",
    "objectives",
    "paper_tracking",
    "design_front",
    "pick_case9",
    "Case9",
    "FRONT_MIN_DESIGNS",
    "front_rows",
]

#: The objectives, in the order of :class:`Objectives` and of the front's columns.
OBJECTIVES: tuple[str, ...] = ("tracking_ratio", "worst_gm_db", "worst_pm_deg", "omega_b_hz")
#: Each objective's sense for the optimiser, which minimises ``sense * value``.
_SENSE = np.array([1.0, -1.0, -1.0, -1.0])
#: The Table VII frequencies of the tracking objective [Hz] (5-300 Hz: at 1 Hz the RMS is
#: the sensor noise's, the same for every controller).
TRACKING_HZ: tuple[float, ...] = tuple(f for f in TABLE_VII_HZ if f >= 5.0)
#: Range of ``gain_ratio``: ``k_p`` over the largest admissible gain [-].
GAIN_RATIO = (0.5, 1.0)
#: Smallest worst-case GM over the plant grid a Case 9 may have [dB] (and at least Case 7's).
GM_WORST_MIN_DB = 5.0
#: Budgets of :func:`design_front`: NSGA-II's population and generations, the grids of the
#: constraints (as :data:`resetlab.paper.autodesign.BUDGETS`), the plant grid's points per
#: parameter, and the front's designs confirmed in simulation at most.
BUDGETS: dict[str, dict[str, int]] = {
    "quick": {"pop_size": 8, "generations": 3, "n_margins": 600, "n_resets": 16,
              "n_simulated": 12, "grid_points": 2, "n_confirm": 3},
    "full": {"pop_size": 32, "generations": 40, "n_margins": 1200, "n_resets": 40,
             "n_simulated": 24, "grid_points": 3, "n_confirm": 6},
}
#: The searched parameters and their boxes: Case 8's and the integrator corner.
_SPACE = {**SEARCH_SPACE, **OPTIONAL_SPACE}
_NAMES = tuple(_SPACE)
#: The objectives given to NSGA-II for an infeasible point (its violation ranks it).
_WORST = tuple(1e9 for _ in OBJECTIVES)


# -- a general NSGA-II on any map ------------------------------------------------------------------
def nsga2(evaluate: Callable[[NDArray], tuple[Sequence[float], float]], lower: Sequence[float],
          upper: Sequence[float], *, n_objectives: int, pop_size: int, generations: int,
          seed: int = 0, initial: Sequence[Sequence[float]] = (),
          map: Callable = map) -> tuple[NDArray, NDArray, NDArray, list]:  # noqa: A002
    """Minimise several objectives under one constraint violation with pymoo's NSGA-II.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(x) -> (objectives, violation, ...)``: ``n_objectives`` finite floats to
        minimise and a violation >= 0 (0: feasible), then anything to keep (returned as it
        is). Picklable when ``map`` ships it to other processes.
    lower, upper : sequence of float
        The box of ``x``, ``lower < upper``.
    n_objectives : int
        Objectives per point (>= 1).
    pop_size : int
        Population (>= 4).
    generations : int
        Generations, the first population included (>= 1).
    seed : int
        Seed of the first population (a Latin hypercube sample) and of NSGA-II.
    initial : sequence of points
        Points placed first in the first population (at most ``pop_size``).
    map : callable
        ``map(function, points)`` returning the results in order (default the builtin).

    Returns
    -------
    (X, F, V, results)
        Every evaluated point, its objectives and its violation (arrays, in evaluation
        order: ``generations * pop_size`` rows), and what ``evaluate`` returned for each.

    Raises
    ------
    resetlab.MissingExtraError
        Without pymoo (the ``design`` extra).
    ValueError
        If the box is empty or a size is out of range, or ``evaluate`` returns another
        number of objectives or a negative or non-finite violation.

    Examples
    --------
    Two objectives with a known front, ``f2 = (1 - sqrt(f1))`` for ``x[1:] = 0``:

    >>> import numpy as np
    >>> from resetlab.paper.pareto import nsga2
    >>> def zdt1(x):
    ...     g = 1 + 9 * np.mean(x[1:])
    ...     return (x[0], g * (1 - np.sqrt(x[0] / g))), 0.0
    >>> X, F, V, _ = nsga2(zdt1, [0] * 4, [1] * 4, n_objectives=2, pop_size=24,
    ...                    generations=30)
    >>> X.shape, bool(np.all(V == 0))
    ((720, 4), True)
    """
    pymoo = _pymoo()
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if lo.ndim != 1 or lo.shape != hi.shape or not np.all(np.isfinite(lo) & np.isfinite(hi)) \
            or not np.all(lo < hi):
        raise ValueError(f"lower and upper must be finite 1-D boxes of one length with lower < "
                         f"upper; got {lo!r} and {hi!r}")
    n_obj = count(n_objectives, "n_objectives", 1)
    n_pop = count(pop_size, "pop_size", 4)
    n_gen = count(generations, "generations", 1)
    first = _first_population(lo, hi, n_pop, seed, initial)
    problem = pymoo.Problem(n_var=lo.size, n_obj=n_obj, n_ieq_constr=1, xl=lo, xu=hi)
    algorithm = pymoo.NSGA2(pop_size=n_pop, sampling=first, eliminate_duplicates=True)
    algorithm.setup(problem, termination=pymoo.NoTermination(), seed=int(seed), verbose=False)
    xs, fs, vs, results = [], [], [], []
    for _ in range(n_gen):
        population = algorithm.ask()
        X = np.asarray(population.get("X"), dtype=float)
        out = list(map(evaluate, list(X)))
        F, V = _checked(out, len(X), n_obj)
        pymoo.Evaluator().eval(pymoo.StaticProblem(problem, F=F, G=V[:, None]), population)
        algorithm.tell(infills=population)
        xs.append(X), fs.append(F), vs.append(V), results.extend(out)
    return np.vstack(xs), np.vstack(fs), np.concatenate(vs), results


class _Pymoo:
    """The pymoo names :func:`nsga2` uses, imported on first use."""

    def __init__(self) -> None:
        what = "resetlab.paper.pareto.nsga2 runs pymoo's NSGA-II"
        require("pymoo", "design", what)
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.evaluator import Evaluator
        from pymoo.core.problem import Problem
        from pymoo.core.termination import NoTermination
        from pymoo.problems.static import StaticProblem
        from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

        self.NSGA2, self.Evaluator, self.Problem = NSGA2, Evaluator, Problem
        self.NoTermination, self.StaticProblem = NoTermination, StaticProblem
        self.NonDominatedSorting = NonDominatedSorting


@functools.lru_cache(maxsize=1)
def _pymoo() -> _Pymoo:
    return _Pymoo()


def _first_population(lo: NDArray, hi: NDArray, n: int, seed: int,
                      initial: Sequence[Sequence[float]]) -> NDArray:
    from scipy.stats import qmc

    given = np.asarray(initial, dtype=float).reshape(-1, lo.size) if len(initial) else \
        np.empty((0, lo.size))
    if len(given) > n:
        raise ValueError(f"initial holds {len(given)} points; at most pop_size = {n}")
    if np.any((given < lo) | (given > hi)):
        raise ValueError("initial: every point must lie in the box [lower, upper]")
    sample = qmc.LatinHypercube(lo.size, seed=int(seed)).random(n - len(given))
    return np.vstack([given, lo + sample * (hi - lo)])


def _checked(out: list, n: int, n_obj: int) -> tuple[NDArray, NDArray]:
    if len(out) != n:
        raise ValueError(f"map returned {len(out)} results for {n} points")
    F = np.array([np.asarray(o[0], dtype=float) for o in out])
    V = np.array([float(o[1]) for o in out])
    if F.shape != (n, n_obj):
        raise ValueError(f"evaluate must return {n_obj} objectives per point; got an array of "
                         f"shape {F.shape[1:]}")
    if not np.all(np.isfinite(F)):
        raise ValueError("evaluate must return finite objectives (a large value where a point "
                         "is infeasible: its violation ranks it)")
    if not np.all(np.isfinite(V)) or np.any(V < 0):
        raise ValueError(f"evaluate must return a finite violation >= 0; got {V[~(V >= 0)][:1]}")
    return F, V


def non_dominated(F: NDArray) -> NDArray:
    """Indices of the non-dominated rows of ``F`` (every column minimised), in increasing order.

    Parameters
    ----------
    F : array_like, shape (n, m)
        Objectives, one row per point.

    Returns
    -------
    ndarray of int
        The rows no other row dominates (pymoo's non-dominated sorting, first front).

    Examples
    --------
    >>> from resetlab.paper.pareto import non_dominated
    >>> non_dominated([[1.0, 2.0], [2.0, 1.0], [2.0, 2.0]]).tolist()
    [0, 1]
    """
    F = np.asarray(F, dtype=float)
    if len(F) == 0:
        return np.array([], dtype=int)
    front = _pymoo().NonDominatedSorting().do(F,
                                              only_non_dominated_front=True)
    return np.sort(np.asarray(front, dtype=int))


# -- the measures ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Objectives:
    """What the search weighs, for one loop (:func:`objectives`).

    Attributes
    ----------
    tracking_ratio : float
        Largest RMS over the best paper case's, over :data:`TRACKING_HZ` [-].
    worst_gm_db, worst_pm_deg : float
        Smallest GM [dB] and PM [deg] over the stable plants of the grid.
    omega_b_hz : float
        Open-loop crossover on the nominal plant [Hz].
    rms_um : tuple of float
        The RMS tracking errors at :data:`TRACKING_HZ` [um].
    case1_ratio : float
        Largest RMS over Case 1's, over :data:`TRACKING_HZ` [-].
    n_unstable : int
        Plants of the grid with an unstable base-linear loop.
    n_plants : int
        Plants of the grid.
    """

    tracking_ratio: float
    worst_gm_db: float
    worst_pm_deg: float
    omega_b_hz: float
    rms_um: tuple[float, ...]
    case1_ratio: float
    n_unstable: int
    n_plants: int

    def vector(self) -> tuple[float, ...]:
        """The objectives in :data:`OBJECTIVES`' order.

        Returns
        -------
        tuple of float
        """
        return tuple(float(getattr(self, n)) for n in OBJECTIVES)


def paper_tracking(plant=None) -> NDArray:
    """Table VII of the paper's Cases 1-7 at :data:`TRACKING_HZ` on the tracking stage [um].

    Parameters
    ----------
    plant : optional
        The plant; default the calibrated stage.

    Returns
    -------
    ndarray, shape (7, len(TRACKING_HZ))
        Case ``k``'s row ``k - 1`` (read-only; that of the calibrated stage is computed once
        per process).
    """
    return _calibrated_tracking() if plant is None else _tracking(plant)


@functools.lru_cache(maxsize=1)
def _calibrated_tracking() -> NDArray:
    return _tracking(None)


def _tracking(plant) -> NDArray:
    stage = tracking_stage()
    rows = [stage.table({0: discretise(paper_case(k, plant), SAMPLE_TIME)}, TRACKING_HZ)[0]
            for k in range(1, 8)]
    out = np.array(rows)
    out.setflags(write=False)
    return out


def objectives(loop: ResetLoop, *, grid_points: int = 3, reference: NDArray | None = None,
               map: Callable = map) -> Objectives:  # noqa: A002
    """The four objectives of a loop (module docstring), by the scorecard's recipes.

    Parameters
    ----------
    loop : ResetLoop
        The loop on its nominal plant (a :class:`~resetlab.plant.ModalPlant`).
    grid_points : int
        Points per varied parameter of the plant grid (default 3: the scorecard's quick grid).
    reference : ndarray, optional
        The paper cases' RMS at :data:`TRACKING_HZ`, shape (7, n) (default
        :func:`paper_tracking` on the calibrated stage).
    map : callable
        ``map(function, plants)`` for the plant grid (default the builtin).

    Returns
    -------
    Objectives

    Raises
    ------
    resetlab.loop.UnstableLoopError
        If the nominal base-linear loop is unstable.
    resetlab.sim.SimulationDivergedError
        If a tracking run diverges.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.pareto import objectives
    >>> o = objectives(paper_case(7))
    >>> round(o.tracking_ratio, 3), round(o.worst_gm_db, 2), round(o.omega_b_hz, 1)
    (1.074, 4.38, 305.9)
    """
    if not isinstance(loop, ResetLoop):
        raise TypeError(f"loop must be a ResetLoop (DualLoop included); got {describe(loop)}")
    loop.check_stable()
    ref = paper_tracking() if reference is None else np.asarray(reference, dtype=float)
    rms = tracking_stage().table({0: discretise(loop, SAMPLE_TIME)}, TRACKING_HZ)[0]
    robust = robustness(loop, grid_points, map=map)
    return Objectives(
        float(np.max(rms / ref.min(axis=0))), robust.worst("gm_db")[0],
        robust.worst("pm_deg")[0], float(rad_to_hz(margins(loop).omega_b)),
        tuple(float(v) for v in rms), float(np.max(rms / ref[0])), robust.n_unstable,
        robust.n_plants)


# -- the search ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class FrontPoint:
    """One design of the front.

    Attributes
    ----------
    parameters : dict
        The searched parameters (:data:`~resetlab.paper.design_space.SEARCH_SPACE` names and
        ``f_i_hz``).
    gain_ratio : float
        ``k_p`` over the largest admissible gain [-].
    k_p : float
        The gain [-].
    objectives : Objectives
    """

    parameters: dict[str, float]
    gain_ratio: float
    k_p: float
    objectives: Objectives

    def to_dict(self) -> dict:
        """The point as plain JSON values.

        Returns
        -------
        dict
            ``parameters``, ``gain_ratio``, ``k_p``, the objectives, ``rms_um``,
            ``case1_ratio`` and ``n_unstable``.
        """
        o = self.objectives
        return {"parameters": {k: float(v) for k, v in self.parameters.items()},
                "gain_ratio": float(self.gain_ratio), "k_p": float(self.k_p),
                **{n: float(getattr(o, n)) for n in OBJECTIVES},
                "rms_um": list(o.rms_um), "case1_ratio": o.case1_ratio,
                "n_unstable": o.n_unstable}


class _FrontObjective:
    """The search's evaluation of one point (picklable for a Dask map): ``x`` (search
    coordinates) -> ``(objectives * sense, violation, FrontPoint or reason)``."""

    def __init__(self, plant, budget: Mapping[str, int], reference: NDArray) -> None:
        self.plant = plant
        self.grids = {k: budget[k] for k in ("n_margins", "n_resets", "n_simulated")}
        self.omega = hz_to_rad(np.geomspace(*F_MARGINS_HZ, budget["n_margins"]))
        self.grid_points = budget["grid_points"]
        self.reference = np.asarray(reference)

    def parameters(self, x: NDArray) -> tuple[dict[str, float], float]:
        p = {n: _from_x(n, float(v)) for n, v in zip(_NAMES, x[:-1], strict=True)}
        return p, float(x[-1])

    def __call__(self, x: NDArray) -> tuple[tuple[float, ...], float, object]:
        p, ratio = self.parameters(np.asarray(x, dtype=float))
        worst = _WORST
        # quiet on blocks above Nyquist, as the Case 8 search (resetlab.paper.autodesign)
        with np.errstate(all="ignore"), sampling_unchecked():
            try:
                k, reason = self._gain(p, ratio)
                if reason:
                    return worst, _penalty(reason), reason
                e = evaluate_design(p, self.plant, k_p=k, **self.grids)
                if not e.feasible:
                    return worst, e.cost, e.reason
                o = objectives(design_loop(self.plant, p, k),
                               grid_points=self.grid_points, reference=self.reference)
            except Infeasible as exc:
                return worst, _penalty(exc.reason), exc.reason
            except (ValueError, ArithmeticError, np.linalg.LinAlgError, UnstableLoopError,
                    SimulationDivergedError):
                return worst, _penalty("error"), "error"
        if o.n_unstable or not all(math.isfinite(v) for v in o.vector()):
            return worst, max(o.n_unstable, 1) / o.n_plants, "unstable variant"
        return tuple(float(v) for v in _SENSE * o.vector()), 0.0, FrontPoint(p, ratio, k, o)

    def _gain(self, p: dict[str, float], ratio: float) -> tuple[float, str]:
        """``ratio`` times the largest admissible gain, checked again at that gain."""
        omega = self.omega
        L = design_loop(self.plant, p, 1.0).open_loop(omega, 1)
        k_max = _admissible_gain(omega, L)
        if k_max <= 0:
            return 0.0, "no gain"
        k = ratio * k_max
        m = loop_margins(omega, k * L)
        s_peak = float(np.max(np.abs(1.0 / (1.0 + k * L))))
        if not (m.phase_margin >= PM_MIN and m.gain_margin >= GM_MIN and s_peak <= S_PEAK_MAX):
            return k, "no gain"
        return k, ""


def _to_x(name: str, value: float) -> float:
    return math.log(value) if _SPACE[name][2] == "log" else float(value)


def _from_x(name: str, x: float) -> float:
    return math.exp(x) if _SPACE[name][2] == "log" else float(x)


def _coordinates(p: Mapping[str, float], ratio: float) -> NDArray:
    return np.array([*(_to_x(n, p[n]) for n in _NAMES), ratio])


def _box() -> tuple[NDArray, NDArray]:
    lo = [_to_x(n, _SPACE[n][0]) for n in _NAMES] + [GAIN_RATIO[0]]
    hi = [_to_x(n, _SPACE[n][1]) for n in _NAMES] + [GAIN_RATIO[1]]
    return np.array(lo), np.array(hi)


def _case7_point() -> dict[str, float]:
    """Case 7 in the front's parameters (its integrator corner included)."""
    return case7_parameters() | {"f_i_hz": paper_spec(7).tracking.f_i_hz}


@dataclass(frozen=True, eq=False)
class Front:
    """What :func:`design_front` found.

    Attributes
    ----------
    budget : str
    seed : int
    points : tuple of FrontPoint
        The non-dominated feasible designs, by increasing ``tracking_ratio``.
    evaluations : int
        Points evaluated.
    feasible : int
        Feasible evaluations.
    rejected : dict
        Infeasible evaluations by their first failing check.
    grid_points : int
        Points per parameter of the plant grid of the robustness objectives.
    """

    budget: str
    seed: int
    points: tuple[FrontPoint, ...]
    evaluations: int
    feasible: int
    rejected: dict[str, int]
    grid_points: int

    def to_dict(self) -> dict:
        """The front as plain JSON values (``front.json`` of ``make design``).

        Returns
        -------
        dict
            The budget, seed, objectives, grids, counts and every point.
        """
        return {"schema": "resetlab.design-front/1", "budget": self.budget, "seed": self.seed,
                "objectives": list(OBJECTIVES), "tracking_hz": list(TRACKING_HZ),
                "grid_points": self.grid_points, "evaluations": self.evaluations,
                "feasible": self.feasible, "rejected": dict(sorted(self.rejected.items())),
                "points": [p.to_dict() for p in self.points]}


def design_front(plant=None, *, budget: str = "full", seed: int = 0,
                 start: Sequence[tuple[Mapping[str, float], float]] = (),
                 map: Callable = map) -> Front:  # noqa: A002
    """Search the design family for the trade-off of tracking, robustness and crossover.

    Parameters
    ----------
    plant : optional
        The nominal plant (a :class:`~resetlab.plant.ModalPlant`); default the calibrated
        stage.
    budget : {"full", "quick"}
        :data:`BUDGETS`' entry.
    seed : int
        The search's seed (>= 0).
    start : sequence of (dict, float)
        Known designs ``(parameters, k_p)`` (the searched parameters; ``f_i_hz`` Case 7's
        where absent) placed in the first population after Case 7 at its Table V gain, which
        is always there (``make design`` gives Case 8 and Case 7 retuned under the
        constraints). Each gain is taken as its share of the largest admissible one, within
        :data:`GAIN_RATIO`.
    map : callable
        ``map(function, points)`` for the evaluations (a Dask sweep to spread them); the
        front does not depend on it.

    Returns
    -------
    Front

    Raises
    ------
    ValueError
        If ``budget`` is not a key of :data:`BUDGETS` or ``seed`` < 0.
    resetlab.MissingExtraError
        Without pymoo (the ``design`` extra).
    """
    if budget not in BUDGETS:
        raise ValueError(f"budget must be one of {sorted(BUDGETS)}; got {budget!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an int >= 0; got {seed!r}")
    b = BUDGETS[budget]
    reference = paper_tracking(plant)
    plant = plant_or_stage(plant)
    f = _FrontObjective(plant, b, reference)
    known = [(_case7_point(), paper_spec(7).tracking.k_p)]
    known += [(_case7_point() | dict(p), float(k)) for p, k in start]
    lo, hi = _box()
    initial = []
    for p, k in known:
        ratio = min(max(k / _largest_gain(f, p), GAIN_RATIO[0]), GAIN_RATIO[1])
        initial.append(np.clip(_coordinates(p, ratio), lo, hi))
    *_, records = nsga2(f, lo, hi, n_objectives=len(OBJECTIVES), pop_size=b["pop_size"],
                        generations=b["generations"], seed=seed,
                        initial=initial, map=map)
    feasible = [r[2] for r in records if r[1] == 0.0]
    rejected: dict[str, int] = {}
    for r in records:
        if r[1] > 0.0:
            rejected[r[2]] = rejected.get(r[2], 0) + 1
    F = np.array([_SENSE * p.objectives.vector() for p in feasible]).reshape(-1, len(OBJECTIVES))
    front = [feasible[i] for i in non_dominated(F)]
    front = _unique(front)
    front.sort(key=lambda p: (p.objectives.tracking_ratio, -p.objectives.worst_gm_db))
    return Front(budget, int(seed), tuple(front), len(records), len(feasible), rejected,
                 b["grid_points"])


def _unique(points: list[FrontPoint]) -> list[FrontPoint]:
    seen, out = set(), []
    for p in points:
        key = (tuple(p.parameters.values()), p.gain_ratio)
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out


def _largest_gain(f: _FrontObjective, p: dict[str, float]) -> float:
    return _admissible_gain(f.omega, design_loop(f.plant, p, 1.0).open_loop(f.omega, 1))


def _admissible_gain(omega: NDArray, L: NDArray) -> float:
    """Case 8's gain rule: the largest gain of the unit loop ``L`` meeting PM, GM and the
    |S| peak on the grid (0 if none)."""
    return max_gain_with_s_peak(omega, L, PM_MIN, GM_MIN, S_PEAK_MAX)[0]


def _penalty(reason: str) -> float:
    """Case 8's violation of a point rejected for ``reason`` before any band was scanned."""
    return 1.0 + PENALTIES[reason]


# -- Case 9 ------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Case9:
    """Case 9 (:func:`pick_case9`): a design of the front confirmed in the virtual experiment.

    Attributes
    ----------
    point : FrontPoint or None
        The design (None when no candidate passed): the front's design it comes from, its
        gain lowered where the measured margins asked for it, its objectives its own.
    index : int or None
        The front's design it comes from (its index in ``front.points``).
    loop : DualLoop or None
        Its loop.
    simulation : SimulationCheck or None
        Its virtual experiment.
    bound_gm_db : float
        The worst-case GM over the grid a candidate needed [dB]: Case 7's, and at least
        :data:`GM_WORST_MIN_DB`.
    bound_pm_deg : float or None
        The worst-case PM over the grid a candidate needed [deg] (Case 7's), or None when
        it was not asked for (``hold_pm=False``, the default).
    case7_worst_pm_deg : float
        Case 7's worst PM over the grid [deg].
    eligible : int
        Designs of the front within those bounds.
    tried : tuple of str
        Per candidate tried, in order, ``"confirmed"`` or why it failed.
    """

    point: FrontPoint | None
    index: int | None
    loop: object
    simulation: SimulationCheck | None
    bound_gm_db: float
    bound_pm_deg: float | None
    case7_worst_pm_deg: float
    eligible: int
    tried: tuple[str, ...]

    def controller(self):
        """The design as a controller file's contents, named "Case 9".

        Returns
        -------
        resetlab.paper.spec.ControllerSpec

        Raises
        ------
        ValueError
            If no design was confirmed (``point`` is None).
        """
        if self.point is None:
            raise ValueError("no design of the front was confirmed: there is no Case 9")
        o = self.point.objectives
        return design_spec(self.point.parameters, self.point.k_p, "Case 9", (
            "Designed by resetlab.paper.pareto.pick_case9: the lowest Table VII error on the "
            f"virtual stage ({o.tracking_ratio:.3f} of the best paper case's at worst over "
            f"5-300 Hz) on the front whose worst GM over the plant grid is at least Case 7's "
            f"and 5 dB ({o.worst_gm_db:.2f} dB; worst PM {o.worst_pm_deg:.1f} deg), under "
            "PM >= 60 deg, "
            "GM >= 6 dB, peak |S_er,1| <= 6 dB and two resets per period over 20-300 Hz."))


def pick_case9(front: Front, plant=None, *, n_confirm: int | None = None,
               hold_pm: bool = False) -> Case9:
    """Case 9 from the front: the best-tracking design with Case 7's worst GM, confirmed.

    The candidates are the front's designs whose worst GM over the grid is at least Case 7's
    and at least :data:`GM_WORST_MIN_DB` (with ``hold_pm``, whose worst PM is at least Case
    7's too), by increasing tracking ratio; the first the refined constraints and the
    virtual experiment confirm is Case 9. As for Case 8 (``confirm="margins"``), where the
    virtual experiment resets twice per period but measures a PM, GM or |S| peak beyond its
    bound (the describing function is optimistic near the crossover), the gain is lowered
    until the measured margins hold (:func:`resetlab.paper.autodesign.measured_gain`), and
    the design's objectives are measured again at that gain (it must still be within the
    bounds).

    Parameters
    ----------
    front : Front
        :func:`design_front`'s result.
    plant : optional
        Its plant; default the calibrated stage.
    n_confirm : int, optional
        Candidates to try at most (default the budget's).
    hold_pm : bool
        Also hold Case 7's worst PM (Case 7 has the largest of the paper's cases; the
        ``design`` notebook shows what holding it costs in tracking).

    Returns
    -------
    Case9
        With ``point`` None when no candidate passed (``tried`` says why).
    """
    if not isinstance(front, Front):
        raise TypeError(f"front must be a Front (design_front's result); got {describe(front)}")
    n = BUDGETS[front.budget]["n_confirm"] if n_confirm is None else count(n_confirm,
                                                                           "n_confirm", 1)
    reference = paper_tracking(plant)
    plant = plant_or_stage(plant)
    case7 = objectives(paper_case(7, plant), grid_points=front.grid_points, reference=reference)
    gm_bound = max(case7.worst_gm_db, GM_WORST_MIN_DB)
    pm_bound = case7.worst_pm_deg if hold_pm else None
    eligible = [p for p in front.points if p.objectives.worst_gm_db >= gm_bound
                and (pm_bound is None or p.objectives.worst_pm_deg >= pm_bound)]
    tried = []
    for p in eligible[:n]:
        k, lowered = p.k_p, ""
        loop = design_loop(plant, p.parameters, k)
        check = check_constraints(loop)
        if not check.ok:
            tried.append("refined constraints: " + ", ".join(check.violated))
            continue
        sim = confirm_by_simulation(loop)
        if sim.two_resets and not sim.margins_ok:
            k = measured_gain(p.parameters, p.k_p, plant)
            lowered = (f", the gain lowered by {100 * (1 - k / p.k_p):.1f} % for the measured "
                       "margins")
            loop = design_loop(plant, p.parameters, k)
            check = check_constraints(loop)
            sim = confirm_by_simulation(loop) if check.ok else None
        if sim is None or not (sim.two_resets and sim.margins_ok):
            tried.append("simulation: " + ("refined constraints at the lowered gain"
                                           if sim is None else "resets" if not sim.two_resets
                                           else "margins"))
            continue
        o = objectives(loop, grid_points=front.grid_points, reference=reference)
        if o.worst_gm_db < gm_bound or (pm_bound is not None and o.worst_pm_deg < pm_bound):
            tried.append("worst margins at the lowered gain")
            continue
        tried.append("confirmed" + lowered)
        point = FrontPoint(dict(p.parameters), p.gain_ratio * k / p.k_p, k, o)
        return Case9(point, front.points.index(p), loop, sim, gm_bound, pm_bound,
                     case7.worst_pm_deg, len(eligible), tuple(tried))
    return Case9(None, None, None, None, gm_bound, pm_bound, case7.worst_pm_deg, len(eligible),
                 tuple(tried))


#: Designs the front must hold at least (the ``design`` notebook's target).
FRONT_MIN_DESIGNS = 30


def front_rows(case9: Objectives, case7: Objectives, case8: Objectives, robust9, robust7,
               check, simulation, front: Sequence[Mapping[str, float]]) -> list:
    """The ``design`` notebook's results on Case 9 and the front, its targets as verdicts.

    Parameters
    ----------
    case9, case7, case8 : Objectives
        :func:`objectives` of Case 9, paper Case 7 and Case 8 (the search's grid).
    robust9, robust7 : resetlab.paper.scorecard.Robustness
        Case 9's and Case 7's robustness on the scorecard's grid
        (:func:`resetlab.paper.scorecard.robustness`).
    check : resetlab.paper.constraints.ConstraintCheck
        :func:`~resetlab.paper.constraints.check_constraints` on Case 9's loop.
    simulation : resetlab.paper.constraints.SimulationCheck
        :func:`~resetlab.paper.constraints.confirm_by_simulation` on Case 9's loop.
    front : sequence of mapping
        The front's designs (``front.json``'s points: ``omega_b_hz`` used).

    Returns
    -------
    list of resetlab.paper.results.ResultRow
        Case 9's objectives, worst margins on the scorecard's grid and measured margins; the
        targets: better tracking than every paper case at every Table VII frequency from 5
        to 300 Hz (``tracking_ratio < 1``), a worst GM over the grid at least Case 7's and
        at least :data:`GM_WORST_MIN_DB`, a worst PM at least Case 7's, the constraints
        met with refined margins and in the virtual experiment, and at least
        :data:`FRONT_MIN_DESIGNS` designs on the front, and Case 8 its largest omega_b (no
        design of the front above Case 8's, to rounding: 1e-9 relative).
    """
    n_front = len(front)
    top = max((float(p["omega_b_hz"]) for p in front), default=math.nan)
    gm9, gm7 = robust9.worst("gm_db")[0], robust7.worst("gm_db")[0]
    pm9, pm7 = robust9.worst("pm_deg")[0], robust7.worst("pm_deg")[0]
    sim, c = simulation, check
    grid = f"{robust9.n_plants} plants"
    return [
        result("design", 9, "tracking_ratio", case9.tracking_ratio, "1",
               "largest Table VII RMS (5-300 Hz) over the best paper case's, virtual stage"),
        result("design", 9, "case1_ratio", case9.case1_ratio, "1",
               "largest Table VII RMS (5-300 Hz) over Case 1's"),
        result("design", 9, "worst_gm", gm9, "dB", f"over the scorecard's grid ({grid})"),
        result("design", 9, "worst_pm", pm9, "deg", f"over the scorecard's grid ({grid})"),
        result("design", 9, "omega_b", case9.omega_b_hz, "Hz", "predicted"),
        result("design", 9, "measured_pm", sim.pm_deg, "deg", "virtual experiment"),
        result("design", 9, "measured_gm", sim.gm_db, "dB", "virtual experiment"),
        result("design", 9, "measured_s_peak", sim.s_peak_db, "dB", "virtual experiment"),
        claim("tracks_better_than_every_paper_case", case9.tracking_ratio < 1.0,
              f"worst RMS over the best paper case's at 5-300 Hz: {case9.tracking_ratio:.4f}",
              case=9),
        claim("worst_gm_at_least_case7_and_5db", gm9 >= max(gm7, GM_WORST_MIN_DB),
              f"{gm9:.2f} dB against Case 7's {gm7:.2f} dB ({grid})", case=9),
        claim("worst_pm_at_least_case7", pm9 >= pm7,
              f"{pm9:.2f} deg against Case 7's {pm7:.2f} deg ({grid})", case=9),
        claim("constraints_met_predicted", c.ok,
              f"PM {c.pm_deg:.2f} deg, GM {c.gm_db:.2f} dB, |S| {c.s_peak_db:.2f} dB, "
              f"{c.resets_max} resets per period at most", case=9),
        claim("confirmed_in_simulation", sim.two_resets and sim.margins_ok,
              f"two resets per period at {sim.f_hz.size} frequencies: {sim.two_resets}; "
              f"measured PM {sim.pm_deg:.2f} deg, GM {sim.gm_db:.2f} dB, |S| "
              f"{sim.s_peak_db:.2f} dB", case=9),
        claim("front_holds_at_least_30_designs", n_front >= FRONT_MIN_DESIGNS,
              f"{n_front} non-dominated designs", case=0),
        claim("largest_omega_b_on_the_front", top <= case8.omega_b_hz * (1 + 1e-9),
              f"the front's largest omega_b {top:.2f} Hz, Case 8's {case8.omega_b_hz:.2f} Hz",
              case=8),
    ]
