"""The automatic design's constraints, checked on any loop: refined, and in the virtual experiment.

The paper's constraints on a design (:mod:`resetlab.paper.autodesign` searches under
them; the scorecard reports them on any controller):

- ``PM >= 60 deg`` and ``GM >= 6 dB`` (the tuning rule of Sec. IV-A);
- ``max |S_er,1| <= 6 dB`` (the sensitivity-peak constraint of Sec. IV-B);
- two resets per period from 20 to 300 Hz (Sec. IV-B/C, the HOSIDF assumption),
  predicted by the pseudo-sensitivity (:meth:`resetlab.loop.ResetLoop.pseudo_sensitivity`,
  :data:`N_HARMONICS` odd harmonics) and counted on the simulated sampled loop;
- a stable base-linear closed loop.

:func:`check_constraints` checks them with refined margins (crossings refined by
Brent's method, the |S| peak by a bounded search) and predicted resets;
:func:`confirm_by_simulation` runs the virtual experiment (the 30 us sampled loop of
:mod:`resetlab.sim`): resets per period counted at frequencies over 20-300 Hz, and
omega_b, PM, GM and the |S| peak measured from sine responses as a lab would
(:mod:`resetlab.experiment`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from .._validate import count, describe, positive_scalar
from ..experiment import measure_responses
from ..loop import DualLoop, ResetLoop, UnstableLoopError
from ..margins import loop_margins
from ..units import db_to_mag, deg_to_rad, hz_to_rad, mag_to_db, rad_to_deg, rad_to_hz
from .cases import SAMPLE_TIME

__all__ = [
    "PM_MIN_DEG",
    "GM_MIN_DB",
    "S_PEAK_MAX_DB",
    "PM_MIN",
    "GM_MIN",
    "S_PEAK_MAX",
    "RESETS_BAND_HZ",
    "N_HARMONICS",
    "F_MARGINS_HZ",
    "N_MARGINS_FINE",
    "ConstraintCheck",
    "SimulationCheck",
    "fine_grid",
    "refined_s_peak",
    "predicted_resets",
    "check_constraints",
    "measured_margins",
    "confirm_by_simulation",
]

#: The paper's tuning rule (Sec. IV-A) and sensitivity-peak constraint (Sec. IV-B).
PM_MIN_DEG = 60.0
GM_MIN_DB = 6.0
S_PEAK_MAX_DB = 6.0
#: Band where two resets per period are required [Hz] (around the paper's 80-160 Hz
#: problem band; the multiple_reset notebook's scan).
RESETS_BAND_HZ = (20.0, 300.0)
#: Odd harmonics up to this order in the reset prediction: fewer miss more of the multiple
#: resets that simulation shows on the paper's Cases 4 and 5 (and even 31 miss some).
N_HARMONICS = 31

#: The band of the margins' grids [Hz].
F_MARGINS_HZ = (10.0, 5000.0)
#: Points of the refined checks' margin grid over :data:`F_MARGINS_HZ`.
N_MARGINS_FINE = 3000
_N_RESETS_FINE = 120  # the refined reset prediction over RESETS_BAND_HZ
_N_CONFIRM_FREQUENCIES = 40  # the confirmation's simulated frequencies over RESETS_BAND_HZ

#: The bounds in the library's units: PM [rad], GM and the |S| peak [ratio].
PM_MIN = float(deg_to_rad(PM_MIN_DEG))
GM_MIN = float(db_to_mag(GM_MIN_DB))
S_PEAK_MAX = float(db_to_mag(S_PEAK_MAX_DB))
#: A margin constraint is reported binding when its slack is below this (PM [deg], GM [dB],
#: |S| [dB]).
_BINDING = {"pm": 0.05, "gm": 0.02, "s_peak": 0.02}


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


def predicted_resets(loop: ResetLoop, omega: NDArray) -> NDArray:
    """Predicted resets per period (the pseudo-sensitivity with :data:`N_HARMONICS` harmonics).

    Parameters
    ----------
    loop : ResetLoop
        A reset loop.
    omega : ndarray
        Frequencies [rad/s].

    Returns
    -------
    ndarray
        Resets per period at each frequency.
    """
    return loop.pseudo_sensitivity(omega, N_HARMONICS).resets_per_period


# -- refined checks -----------------------------------------------------------------------------
def fine_grid() -> NDArray:
    """The refined checks' margin grid, log-spaced over :data:`F_MARGINS_HZ`.

    Returns
    -------
    ndarray
        Frequencies [rad/s].
    """
    return hz_to_rad(np.geomspace(*F_MARGINS_HZ, N_MARGINS_FINE))


def refined_s_peak(loop: ResetLoop, omega: NDArray) -> tuple[float, float]:
    """Peak of ``|S_er,1|`` and where: the grid's, refined between its neighbours.

    Parameters
    ----------
    loop : ResetLoop
        The loop.
    omega : ndarray
        Increasing frequencies [rad/s].

    Returns
    -------
    (float, float)
        The peak [ratio] and its frequency [rad/s].
    """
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


def check_constraints(loop: DualLoop, *, n_margins: int = N_MARGINS_FINE,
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
    >>> from resetlab.paper.constraints import check_constraints
    >>> check_constraints(paper_case(7)).ok
    True
    >>> c = check_constraints(paper_case(4))
    >>> c.violated, c.resets_max, round(c.f_multiple_resets_hz[1], 1)
    (('resets',), 6, 59.6)
    """
    loop = _as_loop(loop)
    w = hz_to_rad(np.geomspace(*F_MARGINS_HZ, count(n_margins, "n_margins", 100)))
    wr = hz_to_rad(np.geomspace(*RESETS_BAND_HZ, count(n_resets, "n_resets", 2)))
    m = loop.margins(w)
    s, ws = refined_s_peak(loop, w)
    n_r = predicted_resets(loop, wr) if loop.reset is not None else np.full(wr.size, 2)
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



# -- simulation -----------------------------------------------------------------------------------
def measured_margins(loop: ResetLoop, dt: float) -> tuple[float, float, float, float]:
    """omega_b, PM, GM and |S| peak of the sampled loop, measured from sine responses.

    The sines are placed near the predicted crossings and |S| peak.

    Parameters
    ----------
    loop : ResetLoop
        The loop (continuous: discretised at ``dt``).
    dt : float
        Sample time [s].

    Returns
    -------
    (float, float, float, float)
        omega_b [Hz], PM [deg], GM [dB], |S| peak [dB].
    """
    w = fine_grid()
    pred = loop.margins(w)
    _, ws = refined_s_peak(loop, w)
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
    >>> from resetlab.paper.constraints import confirm_by_simulation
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
    measured = measured_margins(loop, dt) if margins else (math.nan,) * 4
    return SimulationCheck(rad_to_hz(band.omega), nr, bool(np.all(np.abs(nr - 2.0) < 1e-9)),
                           *measured, dt)
