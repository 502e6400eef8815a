"""Calibration of the P-621.1CD model against the paper's Table VI.

The paper gives no plant model. This module fits the parameters of the modal
model of :mod:`resetlab.plant` so that the loop characteristics computed with
the paper's experimental controllers (Table V, with the Table II CgLps and
Table IV shaping filters) match Table VI (omega_b, PM, GM, omega_c of the
seven cases), with ``scipy.optimize.least_squares`` under physical bounds.

Residuals, all dimensionless:

- each Table VI cell as ``(model - paper)/tolerance``, the tolerance being the
  one stated in ``expected/`` (so a residual of 1 is the edge of the test);
- soft priors from the paper's text (first resonance 710 Hz and second mode
  1150 Hz, +-1 %; a higher mode at the 2582 Hz tracking notch, +-3 %) and weak
  regularisation of what Table VI cannot identify (modal damping about 0.02,
  lag about 3 kHz, residue ratios r_2/r_1 ~ 0.1 and r_3/r_1 ~ 0.05, each
  within a factor 2-3). Without them the fit is as good but drifts to the
  bounds along flat directions: Table VI determines only about four parameter
  combinations (K, tau + 1/w_a, and mixtures of the first two modes);
- a one-sided residual keeping the inner NRC loop's least-damped closed-loop
  pole at damping >= 0.005 (the NRC loop gain is ``|G|/K`` and its phase
  crossover sits near the third mode, which Table VI hardly constrains).

Four cells are left out of the fit, because first-harmonic analysis cannot
match them with any plant (:func:`case5_contradiction`): Cases 4-7 share one
linear controller, and the 20 deg CgLp's ``|H_1|`` is below the 15 deg one's
over 250-400 Hz, so omega_b(5) < omega_b(4) and omega_b(7) < omega_b(6) for
every plant, while the paper reports 325.1 vs 310.5 and 313.3 Hz; and the
20 deg CgLp adds about 4.5 deg more phase at the crossover than the 15 deg
one, while the paper's PM differ by 0.7 and 1.7 deg.

For speed the fit evaluates the characteristics on a fixed 3000-point grid
(5 Hz - 12 kHz, 0.26 % spacing) with the plant-independent controller part
cached, each crossing located by interpolation in log-frequency
(:func:`resetlab.margins.loop_margins`, the same function the
virtual experiment applies to measured points; error far inside the
tolerances); the results reported are then recomputed with
:class:`resetlab.loop.DualLoop` and root refinement.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from ..lti import evaluate
from ..margins import loop_margins
from ..plant import ModalPlant, Mode
from ..units import hz_to_rad, mag_to_db, rad_to_deg, rad_to_hz
from .cases import (
    CASES,
    F_FIRST_RESONANCE_HZ,
    NRC_N,
    TABLE_VI,
    case_cglp,
    paper_case,
)

__all__ = [
    "PARAMETERS",
    "EXCLUDED_CELLS",
    "PRIORS",
    "CalibrationCell",
    "PlantCalibration",
    "TABLE_VI_TOLERANCE",
    "table_vi_targets",
    "model_cells",
    "calibrate_plant",
    "case5_contradiction",
    "parameter_sensitivity",
    "inner_loop_min_damping",
    "inner_loop_poles",
]

#: Free parameters: (name, lower, upper); fitted as natural logs.
PARAMETERS = (
    ("gain", 0.05, 5.0),  # K = G(0) [output/V]
    ("delay", 45e-6, 400e-6),  # tau [s]
    ("f_lag_hz", 500.0, 20000.0),  # amplifier/actuator lag corner
    ("f1_hz", 690.0, 730.0),  # first resonance (paper: 710 Hz)
    ("f2_hz", 1100.0, 1200.0),  # second mode (paper: 1150 Hz)
    ("f3_hz", 2000.0, 3000.0),  # higher mode (paper: >= 2000 Hz; notch N_2 at 2582 Hz)
    ("zeta1", 0.002, 0.05),  # lightly damped first mode
    ("zeta2", 0.002, 0.10),
    ("zeta3", 0.002, 0.10),
    ("r2_over_r1", 0.005, 5.0),
    ("r3_over_r1", 0.005, 5.0),
)
_NAMES = tuple(p[0] for p in PARAMETERS)
_LOWER = np.log([p[1] for p in PARAMETERS])
_UPPER = np.log([p[2] for p in PARAMETERS])

#: Soft priors {name: (kind, centre, sigma)}: (v - c)/sigma ("lin") or ln(v/c)/ln(sigma) ("log").
PRIORS = {
    "f1_hz": ("lin", 710.0, 7.1), "f2_hz": ("lin", 1150.0, 11.5), "f3_hz": ("lin", 2582.0, 77.5),
    "f_lag_hz": ("log", 3000.0, 2.0),
    "zeta1": ("log", 0.02, 3.0), "zeta2": ("log", 0.02, 3.0), "zeta3": ("log", 0.02, 3.0),
    "r2_over_r1": ("log", 0.1, 3.0), "r3_over_r1": ("log", 0.05, 3.0),
}

#: Cells no plant can match under first-harmonic analysis (see module docstring).
EXCLUDED_CELLS = {
    ("omega_b", 5): "Cases 4 and 5 share C_t and the 20 deg CgLp's |H_1| is below the 15 deg "
                    "one's near crossover, so omega_b(5) < omega_b(4) for any plant",
    ("omega_b", 7): "as for Case 5, with the shaping filter: omega_b(7) < omega_b(6) for any plant",
    ("pm", 5): "the 20 deg CgLp adds about 4.5 deg more phase than the 15 deg one at the "
               "crossover; the paper's PM(5) - PM(4) is 0.7 deg",
    ("pm", 7): "as for Case 5, with the shaping filter; the paper's PM(7) - PM(6) is 1.7 deg",
}

QUANTITIES = ("omega_b", "pm", "gm", "omega_c")
MIN_INNER_DAMPING = 0.005
_GRID_HZ = np.geomspace(5.0, 12000.0, 3000)


@dataclass(frozen=True)
class CalibrationCell:
    """One Table VI cell: the paper's value, the model's, the tolerance, in the fit or not.

    Attributes
    ----------
    quantity : str
        ``omega_b``, ``pm``, ``gm`` or ``omega_c``.
    case : int
        The case number, 1-7.
    unit : str
        ``Hz``, ``deg`` or ``dB``.
    paper : float
        Table VI's value [unit].
    model : float
        The calibrated model's value [unit].
    tolerance : float
        The allowed absolute difference [unit] (:data:`TABLE_VI_TOLERANCE`).
    in_fit : bool
        False for the cells of :data:`EXCLUDED_CELLS`, which the fit leaves out.
    """

    quantity: str
    case: int
    unit: str
    paper: float
    model: float
    tolerance: float
    in_fit: bool

    @property
    def within(self) -> bool:
        """True if the model's value is within the tolerance of the paper's."""
        return abs(self.model - self.paper) <= self.tolerance


@dataclass(frozen=True)
class PlantCalibration:
    """Result of :func:`calibrate_plant`.

    Attributes
    ----------
    plant : ModalPlant
        The best fit.
    cost : float
        ``0.5 sum r^2`` of the fit's residuals (cells in the fit, priors, stability).
    starts : tuple of (float, ModalPlant)
        Cost and optimum of every start, best first (the spread shows non-uniqueness).
    cells : tuple of CalibrationCell
        All 28 cells, recomputed with :class:`resetlab.loop.DualLoop`.
    seconds : float
        Wall time.
    converged : bool
        Whether the best start met least_squares' tolerances (False: it stopped at
        ``max_nfev``; the fit can still be good, as the cells show).
    """

    plant: ModalPlant
    cost: float
    starts: tuple
    cells: tuple
    seconds: float
    converged: bool

    @property
    def n_within(self) -> int:
        """The number of cells (of all 28) within tolerance."""
        return sum(c.within for c in self.cells)


#: Model tolerance of each Table VI quantity: ``(atol, rtol, unit)`` (``expected/README.md``).
TABLE_VI_TOLERANCE = {"omega_b": (0.0, 0.03, "Hz"), "pm": (2.0, 0.0, "deg"),
                      "gm": (0.5, 0.0, "dB"), "omega_c": (0.0, 0.03, "Hz")}


def table_vi_targets() -> dict:
    """Table VI (:data:`TABLE_VI`) with the model tolerances of :data:`TABLE_VI_TOLERANCE`.

    The tests hold both against ``expected/``.

    Returns
    -------
    dict
        ``{(quantity, case): (value, tolerance, unit)}`` for the 28 cells; the tolerance is
        ``atol + rtol |value|`` in ``unit``.
    """
    out = {}
    for k, values in TABLE_VI.items():
        for q, v in zip(QUANTITIES, values, strict=True):
            atol, rtol, unit = TABLE_VI_TOLERANCE[q]
            out[(q, k)] = (v, atol + rtol * abs(v), unit)
    return out


def _plant(x: NDArray, provenance: dict | None = None) -> ModalPlant:
    v = dict(zip(_NAMES, np.exp(np.asarray(x, dtype=float)), strict=True))
    ratios = np.array([1.0, v["r2_over_r1"], v["r3_over_r1"]])
    modes = tuple(Mode(hz_to_rad(v[f"f{i}_hz"]), v[f"zeta{i}"], r)
                  for i, r in zip((1, 2, 3), ratios / ratios.sum(), strict=True))
    return ModalPlant(v["gain"], v["delay"], hz_to_rad(v["f_lag_hz"]), modes, provenance or {})


def _vector(plant: ModalPlant) -> NDArray:
    if len(plant.modes) != 3:
        raise ValueError(f"calibration fits three modes; the start has {len(plant.modes)}")
    m = plant.modes
    v = [plant.gain, plant.delay, rad_to_hz(plant.omega_lag), *(rad_to_hz(x.omega) for x in m),
         *(x.zeta for x in m), m[1].residue / m[0].residue, m[2].residue / m[0].residue]
    return np.log(v)


def default_start() -> ModalPlant:
    """A plausible hand-chosen start (delay 180 us, lag 3 kHz, modes 710/1150/2582 Hz)."""
    return _plant(np.log([0.5, 180e-6, 3000.0, 710.0, 1150.0, 2582.0, 0.02, 0.03, 0.02,
                          0.2 / 0.7, 0.1 / 0.7]))


class _Evaluator:
    """Table VI characteristics on the fixed grid, controllers cached (the fit's inner loop)."""

    def __init__(self, probe: ModalPlant) -> None:
        self.f = _GRID_HZ
        self.w = hz_to_rad(self.f)
        self.chain = {}
        for k in CASES:
            loop = paper_case(k, probe, check_stability=False)
            h1 = (np.ones_like(self.w, dtype=complex) if loop.reset is None else
                  loop.reset_hosidf(self.w, 1))
            self.chain[k] = h1 * evaluate(loop.tracking, self.w)
        w_a = NRC_N * hz_to_rad(F_FIRST_RESONANCE_HZ)
        self.allpass = (1j * self.w - w_a) / (1j * self.w + w_a)  # C_d = allpass/K

    def cells(self, plant: ModalPlant) -> dict:
        g = plant(1j * self.w)
        p = g / (1.0 + g / plant.gain * self.allpass)
        out = {}
        for k in CASES:
            L = self.chain[k] * p
            try:
                ch = loop_margins(self.w, L, L / (1.0 + L))
                vals = (rad_to_hz(ch.omega_b), rad_to_deg(ch.phase_margin),
                        mag_to_db(ch.gain_margin), rad_to_hz(ch.omega_c))
            except ValueError:  # no crossover on the grid: the residual takes a penalty
                vals = (np.nan,) * 4
            out.update({(q, k): v for q, v in zip(QUANTITIES, vals, strict=True)})
        return out


def inner_loop_min_damping(plant: ModalPlant, pade_order: int = 8) -> float:
    """Least damping ratio of the NRC inner closed loop, its pole at s = 0 (gamma = 1) excluded.

    Negative means the inner loop is unstable. The delay enters by a Pade approximation.

    Parameters
    ----------
    plant : ModalPlant
        The plant (its DC gain sets the NRC's gain).
    pade_order : int
        Order of the Pade approximation of the delay.

    Returns
    -------
    float
        ``min(-Re p / |p|)`` over the poles but the one nearest 0 [-].
    """
    poles = inner_loop_poles(plant, pade_order)
    poles = poles[np.argsort(np.abs(poles))][1:]
    return float(np.min(-poles.real / np.abs(poles)))


def inner_loop_poles(plant: ModalPlant, pade_order: int = 8) -> NDArray[np.complex128]:
    """Poles of the NRC inner loop ``G/(1 + G C_d)``, the delay by its Pade approximation.

    The closed loop's state matrix is assembled from the modal plant's own realisation (a
    second-order block per mode, the lag, the Pade filter in companion form) and the NRC's
    first-order state: the poles of python-control's ``feedback`` of
    :meth:`~resetlab.plant.ModalPlant.realisation`, an order of magnitude faster, as the fit
    evaluates them at every step (``make bench`` measures the ratio).

    Parameters
    ----------
    plant : ModalPlant
        The plant (its DC gain sets the NRC's gain).
    pade_order : int
        Order of the Pade approximation of the delay (unused without a delay).

    Returns
    -------
    ndarray of complex
        The closed loop's poles [rad/s], in no particular order.
    """
    w_a = NRC_N * hz_to_rad(F_FIRST_RESONANCE_HZ)
    # G without its delay: modal blocks (states x, x'), their sum into the lag, gain K
    n_m = 2 * len(plant.modes)
    a_g = np.zeros((n_m + 1, n_m + 1))
    b_g = np.zeros(n_m + 1)
    for i, m in enumerate(plant.modes):
        a_g[2 * i, 2 * i + 1] = 1.0
        a_g[2 * i + 1, 2 * i:2 * i + 2] = (-m.omega**2, -2.0 * m.zeta * m.omega)
        b_g[2 * i + 1] = 1.0
        a_g[n_m, 2 * i] = plant.omega_lag * m.residue * m.omega**2
    a_g[n_m, n_m] = -plant.omega_lag
    c_g = np.zeros(n_m + 1)
    c_g[n_m] = plant.gain
    # the delay's Pade filter u -> v: companion form of num/den
    if plant.delay > 0:
        num, den = (np.asarray(c, dtype=float) for c in ct.pade(plant.delay, pade_order))
        num, den = num / den[0], den / den[0]
        num = np.concatenate([np.zeros(den.size - num.size), num])
        n_p = den.size - 1
        a_p = np.zeros((n_p, n_p))
        a_p[0] = -den[1:]
        a_p[1:, :-1] = np.eye(n_p - 1)
        b_p = np.zeros(n_p)
        b_p[0] = 1.0
        c_p, d_p = num[1:] - num[0] * den[1:], num[0]
    else:
        a_p, b_p, c_p, d_p = np.zeros((0, 0)), np.zeros(0), np.zeros(0), 1.0
    # C_d = (s - w_a)/(K (s + w_a)) = (1 - 2 w_a/(s + w_a))/K on y = c_g x_g; u = -C_d y
    n_p, n_g = a_p.shape[0], a_g.shape[0]
    a = np.zeros((n_p + n_g + 1, n_p + n_g + 1))
    d_c, c_c = 1.0 / plant.gain, -2.0 * w_a / plant.gain
    u_g, u_c = -d_c * c_g, -c_c  # u = u_g . x_g + u_c x_c
    p, g, c = slice(0, n_p), slice(n_p, n_p + n_g), n_p + n_g
    a[p, p] = a_p
    a[p, g] = np.outer(b_p, u_g)
    a[p, c] = b_p * u_c
    a[g, p] = np.outer(b_g, c_p)  # v = c_p x_p + d_p u
    a[g, g] = a_g + d_p * np.outer(b_g, u_g)
    a[g, c] = d_p * b_g * u_c
    a[c, g] = c_g
    a[c, c] = -w_a
    return np.linalg.eigvals(a)


def _prior_residuals(x: NDArray) -> NDArray:
    v = dict(zip(_NAMES, np.exp(x), strict=True))
    return np.array([(v[n] - c) / s if kind == "lin" else np.log(v[n] / c) / np.log(s)
                     for n, (kind, c, s) in PRIORS.items()])


def _residuals(x, ev: _Evaluator, targets: dict) -> NDArray:
    plant = _plant(x)
    cells = ev.cells(plant)
    r = [(cells[key] - val) / tol if np.isfinite(cells[key]) else 50.0
         for key, (val, tol, _) in targets.items() if key not in EXCLUDED_CELLS]
    hinge = max(0.0, MIN_INNER_DAMPING - inner_loop_min_damping(plant)) / 1e-3
    return np.concatenate([r, _prior_residuals(x), [hinge]])


def _starts(n_starts: int, seed: int, start: ModalPlant | None, ev: _Evaluator,
            omega_b1: float) -> list:
    """The given (or default) start, then random starts in the bounds with K put on Case 1.

    ``omega_b1`` is Case 1's target crossover [rad/s].
    """
    rng = np.random.default_rng(seed)
    first = _vector(start or default_start())
    out = [first]
    i_b = np.argmin(np.abs(ev.w - omega_b1))
    while len(out) < n_starts:
        x = _LOWER + (_UPPER - _LOWER) * rng.uniform(0.05, 0.95, _LOWER.size)
        g = _plant(x)(1j * ev.w[i_b])
        l1 = ev.chain[1][i_b] * g / (1.0 + g / np.exp(x[0]) * ev.allpass[i_b])
        x[0] -= np.log(abs(l1))  # L_1 is proportional to K: put Case 1's crossover on target
        if _LOWER[0] < x[0] < _UPPER[0]:
            out.append(x)
    return out


def model_cells(plant: ModalPlant, omega: NDArray | None = None) -> dict:
    """``{(quantity, case): value}`` in Table VI units, by :class:`~resetlab.DualLoop`, refined.

    Parameters
    ----------
    plant : ModalPlant
        The plant of the seven cases.
    omega : ndarray, optional
        Increasing grid of the margin and bandwidth searches [rad/s]; default 5-12000 Hz,
        3000 log-spaced points.

    Returns
    -------
    dict
        ``{(quantity, case): value}``: ``omega_b`` [Hz], ``pm`` [deg], ``gm`` [dB] and
        ``omega_c`` [Hz] of Cases 1-7.

    Raises
    ------
    ValueError
        If a case's loop has no crossover on the grid or ``omega`` is not a valid grid.
    """
    w = hz_to_rad(_GRID_HZ) if omega is None else omega
    out = {}
    for k in CASES:
        loop = paper_case(k, plant, check_stability=False)
        m = loop.margins(w)
        out.update({("omega_b", k): rad_to_hz(m.omega_b), ("pm", k): rad_to_deg(m.phase_margin),
                    ("gm", k): mag_to_db(m.gain_margin), ("omega_c", k): rad_to_hz(
                        loop.bandwidth(w))})
    return out


def calibrate_plant(start: ModalPlant | None = None, n_starts: int = 6, max_nfev: int = 60,
                    seed: int = 0) -> PlantCalibration:
    """Fit the modal model to Table VI (see the module docstring for the residuals).

    Parameters
    ----------
    start : ModalPlant, optional
        First starting point (three modes); default ``default_start()``.
    n_starts : int
        Number of starts: ``start`` and ``n_starts - 1`` random ones in the bounds.
    max_nfev : int
        Function evaluations per start (``least_squares``).
    seed : int
        Seed of the random starts.

    Returns
    -------
    PlantCalibration
        The best fit (with its provenance), every start's optimum and the 28 cells.

    Raises
    ------
    ValueError
        If ``start`` does not have three modes.

    Warns
    -----
    RuntimeWarning
        If the best fit leaves more than a fifth of the fitted cells outside tolerance.
    """
    t0 = time.perf_counter()
    ev = _Evaluator(start or default_start())
    targets = table_vi_targets()
    fits = []
    for x0 in _starts(n_starts, seed, start, ev, hz_to_rad(targets["omega_b", 1][0])):
        sol = least_squares(_residuals, np.clip(x0, _LOWER + 1e-9, _UPPER - 1e-9),
                            args=(ev, targets), bounds=(_LOWER, _UPPER), method="trf",
                            diff_step=1e-4, x_scale="jac", max_nfev=max_nfev, xtol=1e-8,
                            ftol=1e-8)
        fits.append((float(sol.cost), sol.x, int(sol.status)))
    fits.sort(key=lambda f: f[0])
    cost, x, status = fits[0]
    best = _plant(x)
    values = model_cells(best)
    cells = tuple(CalibrationCell(q, k, unit, val, values[q, k], tol, (q, k) not in EXCLUDED_CELLS)
                  for (q, k), (val, tol, unit) in sorted(targets.items(), key=lambda t: (t[0][1],
                                                                                           t[0][0])))
    seconds = time.perf_counter() - t0
    fitted = [c for c in cells if c.in_fit]
    misses = sum(not c.within for c in fitted)
    if misses > len(fitted) / 5:
        warnings.warn(f"plant calibration did not converge: {misses} of {len(fitted)} fitted "
                      f"cells outside tolerance (least_squares status {status}; raise max_nfev "
                      "or n_starts)", RuntimeWarning, stacklevel=2)
    provenance = {
        "fitted_to": "paper Table VI (omega_b, PM, GM, omega_c of Cases 1-7) with the Table V, "
                     "II and IV controllers, by resetlab.paper.calibration.calibrate_plant",
        "excluded_cells": {f"{q} case {k}": why for (q, k), why in EXCLUDED_CELLS.items()},
        "priors": {k: list(v) for k, v in PRIORS.items()},
        "min_inner_damping": MIN_INNER_DAMPING,
        "cost": cost, "n_starts": n_starts, "max_nfev": max_nfev, "seed": seed,
        "cells_within_tolerance": f"{sum(c.within for c in cells)} of {len(cells)}",
        "residuals": {f"{c.quantity} case {c.case}": round((c.model - c.paper) / c.tolerance, 4)
                      for c in cells},
    }
    plant = _plant(x, provenance)
    return PlantCalibration(plant, cost, tuple((c, _plant(xx)) for c, xx, _ in fits), cells,
                            seconds, status > 0)


def case5_contradiction(omega: NDArray | None = None) -> dict:
    """The plant-independent numbers behind :data:`EXCLUDED_CELLS`.

    The largest ``|H_1|`` of the 20 deg CgLp relative to the 15 deg one [dB] and the
    smallest phase difference [deg] over 250-400 Hz (both with and without their shaping
    filters). With a shared linear part, a negative gain difference makes the 20 deg loop
    cross over lower for every plant.

    Parameters
    ----------
    omega : ndarray, optional
        The frequencies compared [rad/s]; default 250-400 Hz, 200 log-spaced points.

    Returns
    -------
    dict
        ``{"case5_vs_case4": {...}, "case7_vs_case6": {...}}``, each with
        ``max_gain_difference_db`` [dB] and ``min_phase_difference_deg`` [deg].
    """
    w = hz_to_rad(np.geomspace(250.0, 400.0, 200)) if omega is None else omega
    out = {}
    for lo, hi in ((4, 5), (6, 7)):
        h = {k: paper_case(k, default_start(), check_stability=False).reset_hosidf(w, 1)
             * evaluate(case_cglp(k).linear_part, w) for k in (lo, hi)}
        out[f"case{hi}_vs_case{lo}"] = {
            "max_gain_difference_db": float(np.max(mag_to_db(h[hi]) - mag_to_db(h[lo]))),
            "min_phase_difference_deg": float(np.min(rad_to_deg(np.angle(h[hi] / h[lo])))),
        }
    return out


def parameter_sensitivity(plant: ModalPlant, factor: float = 1.1) -> dict:
    """Change of every Table VI cell when each parameter is multiplied by ``factor``.

    Parameters
    ----------
    plant : ModalPlant
        The plant (three modes) whose parameters (:data:`PARAMETERS`) are moved one at a
        time.
    factor : float
        The multiplier of each parameter [-].

    Returns
    -------
    dict
        ``{parameter: {(quantity, case): change}}`` in the cells' units (Hz, deg, dB).

    Raises
    ------
    ValueError
        If ``plant`` does not have three modes, or a moved plant's loop has no crossover on
        the grid.
    """
    base = model_cells(plant)
    x0 = _vector(plant)
    out = {}
    for i, name in enumerate(_NAMES):
        x = x0.copy()
        x[i] += np.log(factor)
        moved = model_cells(_plant(x))
        out[name] = {key: moved[key] - base[key] for key in base}
    return out
