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
from dataclasses import dataclass, replace
from pathlib import Path

from numpy.typing import NDArray

from .._files import write_text
from ..design import tune_loop
from ..loop import DualLoop
from ..lti import evaluate
from ..margins import LoopMargins
from ..units import db_to_mag, deg_to_rad
from .cases import paper_spec
from .spec import ControllerSpec, SpecError, TrackingBlock, load_spec

__all__ = ["TuningResult", "tune_case", "save_tuned", "load_tuned"]

#: The searched parameters (paper units) and the fields of the first notch ``N_1`` they are.
NOTCH_1 = {"f_N1_hz": "f_hz", "Q_11": "q_num", "Q_12": "q_den"}


@dataclass(frozen=True)
class TuningResult:
    """A tuned case: its controller, loop and margins.

    Attributes
    ----------
    case : int
        The case number, 1-7.
    spec : resetlab.paper.spec.ControllerSpec
        The tuned controller: the case's file with the tuned ``k_p`` and ``N_1``.
    loop : resetlab.loop.DualLoop
        ``spec.loop(plant)``.
    margins : resetlab.margins.LoopMargins
        Its margins, with root refinement.
    """

    case: int
    spec: ControllerSpec
    loop: DualLoop
    margins: LoopMargins

    @property
    def tracking(self) -> TrackingBlock:
        """The tuned tracking controller ``C_t``."""
        return self.spec.tracking


def _retuned(spec: ControllerSpec, gain: float | None = None, **notch1: float) -> ControllerSpec:
    """``spec`` with the gain ``k_p`` and the first notch's fields (:data:`NOTCH_1` names)."""
    tracking = spec.tracking if gain is None else replace(spec.tracking, k_p=float(gain))
    if notch1:
        tracking = tracking.with_notch(0, **{NOTCH_1[n]: float(v) for n, v in notch1.items()})
    return replace(spec, tracking=tracking)


def tune_case(k: int, plant, omega: NDArray, pm_min_deg: float = 60.0, gm_min_db: float = 6.0,
              start: ControllerSpec | None = None, box_frequency: float = 0.1,
              box_q: float = 0.3, maxiter: int = 200) -> TuningResult:
    """Tune Case ``k``'s ``k_p`` and ``N_1`` to maximise ``omega_b`` (paper Sec. IV-A).

    :func:`resetlab.design.tune_loop` on the case's loop, with ``k_p`` as its gain
    and ``f_N1_hz``, ``Q_11``, ``Q_12`` (the first notch's ``f_hz``, ``q_num``,
    ``q_den``) as its parameters.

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
    start : ControllerSpec, optional
        Starting point; default the case's file (:func:`resetlab.paper.paper_spec`).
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
        If ``plant`` is neither a python-control LTI nor a plant object, or ``start`` is not
        a ControllerSpec.
    resetlab.paper.spec.SpecError
        If the start's tracking controller has no notch.
    """
    spec0 = paper_spec(k) if start is None else start
    if not isinstance(spec0, ControllerSpec):
        raise TypeError(f"start must be a ControllerSpec or None; got {type(spec0).__name__}")
    n1 = spec0.tracking.with_notch(0).notches[0]

    def loop_of(spec: ControllerSpec) -> DualLoop:
        return spec.loop(plant, check_stability=False)

    # only N_1 and k_p change in the search: L_1 = (L_1 of the start)/(k_p N_1 of the start) N_1
    fixed = loop_of(_retuned(spec0, 1.0)).open_loop(omega, 1) / evaluate(n1.build(), omega)

    def build(gain: float, **notch1) -> DualLoop:
        return loop_of(_retuned(spec0, gain, **notch1))

    def unit_open_loop(**notch1) -> NDArray:
        n = replace(n1, **{NOTCH_1[name]: float(v) for name, v in notch1.items()})
        return fixed * evaluate(n.build(), omega)

    # a local retuning: notch frequency within +-box_frequency, Q factors within +-box_q
    box = {"f_N1_hz": box_frequency, "Q_11": box_q, "Q_12": box_q}
    start_values = {name: getattr(n1, NOTCH_1[name]) for name in box}
    parameters = {name: (start_values[name], start_values[name] / (1.0 + b),
                         start_values[name] * (1.0 + b)) for name, b in box.items()}
    t = tune_loop(build, omega, parameters=parameters, pm_min=deg_to_rad(pm_min_deg),
                  gm_min=db_to_mag(gm_min_db), unit_open_loop=unit_open_loop,
                  maxiter=maxiter, xatol=1e-4, fatol=1e-7)
    return TuningResult(int(k), _retuned(spec0, t.gain, **t.parameters), t.loop, t.margins)


def save_tuned(tuned: dict[int, TuningResult], path: Path | str, grid_hz: tuple) -> Path:
    """Write the tuned controllers (one controller file's data per case) and their grid as JSON.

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
        "controllers": {str(k): t.spec.to_dict() for k, t in sorted(tuned.items())}},
        indent=1) + "\n")


def load_tuned(path: Path | str, grid_hz: tuple) -> dict[int, ControllerSpec]:
    """The tuned controllers written by :func:`save_tuned`, ``{case: ControllerSpec}``.

    Parameters
    ----------
    path : pathlib.Path or str
        The JSON file.
    grid_hz : tuple
        ``(f_min_hz, f_max_hz, n_points)`` the controllers must have been tuned on
        [Hz, Hz, -].

    Returns
    -------
    dict of int to ControllerSpec
        The tuned controller of each case (its ``loop(plant)`` is the tuned loop).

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
        specs = {int(k): load_spec(v) for k, v in data["controllers"].items()}
    except (json.JSONDecodeError, KeyError, TypeError, ValueError, SpecError) as exc:
        raise ValueError(f"{path}: not a tuned-controller file ({exc})") from None
    if grid != tuple(grid_hz):
        raise ValueError(f"{path} was tuned on the grid {list(grid)} (f_min_hz, f_max_hz, "
                         f"n_points), not on {list(grid_hz)}: run the open_loop notebook with "
                         "that grid")
    return specs
