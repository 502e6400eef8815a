"""The paper's tuning procedure (Sec. IV-A): maximise omega_b under PM and GM bounds.

The linear baseline is tuned to maximise the open-loop crossover ``omega_b``
subject to ``PM >= 60 deg`` and ``GM >= 6 dB``; each CgLp case is tuned the
same way with its CgLp (and shaping filter) in the loop, so the linear part
can be more aggressive than the margins would allow without the CgLp's phase
lead. The free parameters are the tracking controller's gain ``k_p`` and its
first notch ``N_1`` (``omega_N1, Q_11, Q_12``); the integrator corner, the
second notch, the low-pass filter and the NRC are held at the paper's values.

Scaling ``k_p`` scales ``L_1`` exactly (reset elements are homogeneous), so
for fixed notch parameters the largest admissible ``k_p`` is found by
bisection on the sampled unit-gain loop; the notch parameters are then
searched with Nelder-Mead, and the final margins recomputed by
:meth:`resetlab.loop.DualLoop.margins` with root refinement (both from
:mod:`resetlab.margins`). The procedure is the library's general
:func:`resetlab.design.tune_loop`; this module gives it the paper's cases.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from numpy.typing import NDArray

from .._files import write_text
from ..design import tune_loop
from ..loop import DualLoop
from ..lti import evaluate, notch
from ..margins import LoopMargins
from ..units import db_to_mag, deg_to_rad, hz_to_rad
from .cases import TrackingSpec, case_cglp, case_loop_blocks, case_spec, tracking_controller

__all__ = ["TuningResult", "tune_case", "case_loop", "save_tuned", "load_tuned"]


@dataclass(frozen=True)
class TuningResult:
    """A tuned case: its tracking controller, loop and margins.

    Attributes
    ----------
    case : int
        The case number, 1-7.
    tracking : TrackingSpec
        The tuned tracking controller (Table V's fields).
    loop : resetlab.loop.DualLoop
        The case's loop with it.
    margins : resetlab.margins.LoopMargins
        Its margins, with root refinement.
    """

    case: int
    tracking: TrackingSpec
    loop: DualLoop
    margins: LoopMargins


def _n1(spec: TrackingSpec, omega: NDArray) -> NDArray:
    """Response of the first notch ``N_1`` of ``spec`` (Eq. 15)."""
    return evaluate(notch(hz_to_rad(spec.f_N1_hz), spec.Q_11, spec.Q_12), omega)


def _loop(k: int, plant, spec: TrackingSpec) -> DualLoop:
    """Case ``k`` around ``plant`` with the tracking controller ``spec``."""
    blocks = case_loop_blocks(k, plant)
    cg = case_cglp(k)
    c_t = tracking_controller(spec)
    tracking = c_t if cg is None else cg.linear_part * c_t
    return DualLoop(plant, blocks["damping"], tracking, blocks["reset"], blocks["shaping"],
                    check_stability=False)


def tune_case(k: int, plant, omega: NDArray, pm_min_deg: float = 60.0, gm_min_db: float = 6.0,
              start: TrackingSpec | None = None, box_frequency: float = 0.1,
              box_q: float = 0.3, maxiter: int = 200) -> TuningResult:
    """Tune Case ``k``'s ``k_p`` and ``N_1`` to maximise ``omega_b`` (paper Sec. IV-A).

    :func:`resetlab.design.tune_loop` on the case's loop, with ``k_p`` as its gain
    and ``f_N1_hz``, ``Q_11``, ``Q_12`` as its parameters.

    Parameters
    ----------
    k : int
        Case 1-7 (its CgLp, shaping filter, integrator corner and fixed filters are kept).
    plant : plant object
        The plant to tune on.
    omega : ndarray
        Increasing grid for the crossover searches [rad/s].
    pm_min_deg : float
        Lower bound on the phase margin [deg].
    gm_min_db : float
        Lower bound on the gain margin [dB].
    start : TrackingSpec, optional
        Starting point; default Table V's controller of the case.
    box_frequency, box_q : float
        Relative half-widths of the search box around the start for the notch
        frequency (10 %) and its Q factors (30 %): ``[start/(1 + box), start (1 + box)]``.
        The search is local on purpose: the paper's experimental controllers were
        "slightly retuned" from its simulated ones, so those lie near Table V; an
        unbounded search runs to a sharp notch on the 710 Hz resonance, a different design.
    maxiter : int
        Iteration limit of the Nelder-Mead search over the notch parameters.

    Returns
    -------
    TuningResult
        The tuned controller, its loop and its refined margins.

    Raises
    ------
    ValueError
        If ``k`` is not a case 1-7, the bounds or ``maxiter`` are out of range, ``omega`` is
        not a valid grid, or no gain meets the bounds (from :func:`resetlab.design.tune_loop`).
    TypeError
        If ``plant`` is neither a python-control LTI nor a plant object.
    """
    spec0 = start or case_spec(k).tracking

    # only N_1 and k_p change in the search: L_1 = (L_1 of the start)/(k_p N_1 of the start) N_1
    fixed = _loop(k, plant, replace(spec0, k_p=1.0)).open_loop(omega, 1) / _n1(spec0, omega)

    def build(gain: float, **notch1) -> DualLoop:
        return _loop(k, plant, replace(spec0, k_p=gain, **notch1))

    def unit_open_loop(**notch1) -> NDArray:
        return fixed * _n1(replace(spec0, **notch1), omega)

    # a local retuning: notch frequency within +-box_frequency, Q factors within +-box_q
    box = {"f_N1_hz": box_frequency, "Q_11": box_q, "Q_12": box_q}
    parameters = {name: (getattr(spec0, name), getattr(spec0, name) / (1.0 + b),
                         getattr(spec0, name) * (1.0 + b)) for name, b in box.items()}
    t = tune_loop(build, omega, parameters=parameters, pm_min=deg_to_rad(pm_min_deg),
                  gm_min=db_to_mag(gm_min_db), unit_open_loop=unit_open_loop,
                  maxiter=maxiter, xatol=1e-4, fatol=1e-7)
    return TuningResult(k, replace(spec0, k_p=t.gain, **t.parameters), t.loop, t.margins)


def case_loop(k: int, plant, spec: TrackingSpec, check_stability: bool = True) -> DualLoop:
    """Case ``k`` around ``plant`` with the tracking controller ``spec`` (its CgLp and C_s kept).

    Parameters
    ----------
    k : int
        Case 1-7: its CgLp, shaping filter and NRC.
    plant : plant object
        The plant of the loop.
    spec : TrackingSpec
        The tracking controller (the CgLp's linear part is put in series with it).
    check_stability : bool
        Check that the base-linear closed loop is stable if True.

    Returns
    -------
    resetlab.loop.DualLoop
        The loop.

    Raises
    ------
    ValueError
        If ``k`` is not a case 1-7.
    TypeError
        If ``plant`` is neither a python-control LTI nor a plant object.
    resetlab.loop.UnstableLoopError
        If ``check_stability`` and a base-linear closed-loop pole is not in the open
        left half-plane.
    """
    loop = _loop(k, plant, spec)
    if check_stability:
        loop.check_stable()
    return loop


def save_tuned(tuned: dict[int, TuningResult], path: Path | str, grid_hz: tuple) -> Path:
    """Write the tuned controllers (Table V's fields per case) and their grid as JSON.

    Written to a temporary name and renamed, so an interrupted write leaves no half file.

    Parameters
    ----------
    tuned : dict of int to TuningResult
        ``{case: result}`` of :func:`tune_case`.
    path : pathlib.Path or str
        The JSON file (its folder is created if missing).
    grid_hz : tuple
        ``(f_min_hz, f_max_hz, n_points)`` of the tuning grid [Hz, Hz, -].

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    return write_text(path, json.dumps({
        "written_by": "resetlab.paper.tuning.tune_case, PM >= 60 deg, GM >= 6 dB",
        "grid_hz": list(grid_hz),
        "tracking": {str(k): asdict(t.tracking) for k, t in sorted(tuned.items())}},
        indent=1) + "\n")


def load_tuned(path: Path | str, grid_hz: tuple) -> dict[int, TrackingSpec]:
    """The tuned controllers written by :func:`save_tuned`, ``{case: TrackingSpec}``.

    Parameters
    ----------
    path : pathlib.Path or str
        The JSON file.
    grid_hz : tuple
        ``(f_min_hz, f_max_hz, n_points)`` the controllers must have been tuned on
        [Hz, Hz, -].

    Returns
    -------
    dict of int to TrackingSpec
        The tuned controller of each case.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (run the ``open_loop`` notebook first).
    ValueError
        If the file is malformed or was tuned on another grid than ``grid_hz``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run the open_loop notebook first (it "
                                "writes the tuned controllers there)")
    try:
        data = json.loads(path.read_text())
        grid = tuple(data["grid_hz"])
        specs = {int(k): TrackingSpec(**v) for k, v in data["tracking"].items()}
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{path}: not a tuned-controller file ({exc})") from None
    if grid != tuple(grid_hz):
        raise ValueError(f"{path} was tuned on the grid {list(grid)} (f_min_hz, f_max_hz, "
                         f"n_points), not on {list(grid_hz)}: run the open_loop notebook with "
                         "that grid")
    return specs
