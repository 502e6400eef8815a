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
:meth:`resetlab.loop.DualLoop.margins` with root refinement.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from .cases import TrackingSpec, case_cglp, case_loop_blocks, case_spec, tracking_controller
from .loop import DualLoop, LoopMargins
from .lti import frequency_response, notch
from .metrics import open_loop_crossover, phase_crossovers
from .units import db_to_mag, deg_to_rad, hz_to_rad

__all__ = ["TuningResult", "max_admissible_gain", "tune_case"]


@dataclass(frozen=True)
class TuningResult:
    """A tuned case: its tracking controller, loop and margins."""

    case: int
    tracking: TrackingSpec
    loop: DualLoop
    margins: LoopMargins


def max_admissible_gain(omega: NDArray, L: NDArray, pm_min: float, gm_min: float,
                        c_max: float = 100.0) -> float:
    """Largest factor ``c`` such that ``c L`` keeps ``PM >= pm_min`` [rad] and ``GM >= gm_min``.

    The loop must also cross 0 dB once only (``|c L| < 1`` above ``omega_b``): with
    a second crossover near a mode the margins no longer describe stability.

    ``L`` is the open loop sampled on the increasing grid ``omega`` [rad/s]. The
    margins of ``c L`` follow the definitions and the interpolation of
    :func:`resetlab.metrics.response_characteristics` (log|L| and the unwrapped
    phase linear in log-frequency), evaluated for many ``c`` from one pass over
    ``L``: scaling moves only the level at which ``log|L|`` is cut. ``c`` is the
    largest admissible gain of a 12 %-step scan of ``[1/c_max, c_max]``, refined
    by bisection towards the next, inadmissible one. Returns 0 if no gain on the
    scan is admissible.
    """
    x = np.log(np.asarray(omega, dtype=float))
    lm = np.log(np.abs(L))
    ph = np.unwrap(np.angle(L))
    pcs = np.array(phase_crossovers(x, ph, -np.inf))  # independent of c
    lm_pc = np.interp(pcs, x, lm) if pcs.size else pcs
    tail_max = np.maximum.accumulate(lm[::-1])[::-1]  # max of log|L| from each sample on

    def admissible(c: float) -> bool:
        d = lm + np.log(c)
        down = np.flatnonzero((d[:-1] >= 0) & (d[1:] < 0))
        if down.size == 0:
            return False
        i = int(down[0])
        xb = x[i] - d[i] * (x[i + 1] - x[i]) / (d[i + 1] - d[i])
        if tail_max[i + 1] + np.log(c) >= 0:  # a second 0 dB crossing above omega_b
            return False
        above = pcs > xb
        gm = np.exp(-(lm_pc[above].max() + np.log(c))) if np.any(above) else np.inf  # smallest
        return bool(np.pi + np.interp(xb, x, ph) >= pm_min and gm >= gm_min)

    scan = np.geomspace(1.0 / c_max, c_max, 161)  # 12 % steps
    ok = np.flatnonzero([admissible(c) for c in scan])
    if ok.size == 0:
        return 0.0
    i = int(ok[-1])
    if i == scan.size - 1:
        return float(scan[-1])
    lo, hi = scan[i], scan[i + 1]
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if admissible(mid) else (lo, mid)
        if hi / lo < 1 + 1e-9:
            break
    return float(lo)


def _n1(spec: TrackingSpec, omega: NDArray) -> NDArray:
    """Response of the first notch ``N_1`` of ``spec`` (Eq. 15)."""
    return frequency_response(notch(hz_to_rad(spec.f_N1_hz), spec.Q_11, spec.Q_12), omega)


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

    Parameters
    ----------
    k : int
        Case 1-7 (its CgLp, shaping filter, integrator corner and fixed filters are kept).
    plant : plant object
        The plant to tune on.
    omega : ndarray
        Increasing grid for the crossover searches [rad/s].
    start : TrackingSpec, optional
        Starting point; default Table V's controller of the case.
    box_frequency, box_q : float
        Relative half-widths of the search box around the start for the notch
        frequency (10 %) and its Q factors (30 %). The search is local on
        purpose: the paper's experimental controllers were "slightly retuned"
        from its simulated ones, so those lie near Table V; an unbounded search
        runs to a sharp notch on the 710 Hz resonance, a different design.
    """
    spec0 = start or case_spec(k).tracking
    pm_min, gm_min = deg_to_rad(pm_min_deg), db_to_mag(gm_min_db)

    def spec_of(x) -> TrackingSpec:
        f, q1, q2 = np.exp(x)
        return replace(spec0, f_N1_hz=float(f), Q_11=float(q1), Q_12=float(q2))

    # only N_1 and k_p change in the search: L_1 = (L_1 of the start)/(k_p N_1 of the start) N_1
    fixed = _loop(k, plant, replace(spec0, k_p=1.0)).open_loop(omega, 1) / _n1(spec0, omega)

    def unit_loop(s: TrackingSpec) -> NDArray:
        return fixed * _n1(s, omega)

    def cost(x) -> float:
        L = unit_loop(spec_of(x))
        c = max_admissible_gain(omega, L, pm_min, gm_min)
        return -open_loop_crossover(omega, c * L) / omega[-1] if c > 0 else 1.0

    x0 = np.log([spec0.f_N1_hz, spec0.Q_11, spec0.Q_12])
    # a local retuning: notch frequency within +-box_frequency, Q factors within +-box_q
    bounds = [(x0[0] - np.log1p(box_frequency), x0[0] + np.log1p(box_frequency))] + [
        (x - np.log1p(box_q), x + np.log1p(box_q)) for x in x0[1:]]
    sol = minimize(cost, x0, method="Nelder-Mead", bounds=bounds,
                   options={"xatol": 1e-4, "fatol": 1e-7, "maxiter": maxiter})
    best = spec_of(sol.x)
    c = max_admissible_gain(omega, unit_loop(best), pm_min, gm_min)
    if c <= 0:
        raise ValueError(f"case {k}: no gain meets PM >= {pm_min_deg} deg and GM >= {gm_min_db} dB")
    # the grid's interpolation can overstate GM near a sharp mode: GM scales as 1/k_p exactly,
    # so correct k_p with the refined margin
    gm_refined = _loop(k, plant, replace(best, k_p=float(c))).margins(omega).gain_margin
    tuned = replace(best, k_p=float(c * min(1.0, gm_refined / gm_min)))
    loop = _loop(k, plant, tuned)
    loop.check_stable()
    return TuningResult(k, tuned, loop, loop.margins(omega))
