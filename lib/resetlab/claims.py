"""The paper's qualitative claims, each checked by code with a verdict and its numbers.

Every function returns a :func:`resetlab.expected.claim` row (value 1 when
the claim holds, 0 when it does not) whose note states the numbers behind
the verdict. The thresholds are stated in each docstring, fixed before the
comparison, and come from the paper's wording or its own tolerances.
"""

from __future__ import annotations

from collections.abc import Mapping

import control as ct
import numpy as np
from numpy.typing import NDArray

from .expected import ResultRow, claim
from .lti import frequency_response
from .metrics import first_crossing
from .reset import CgLp
from .units import mag_to_db, rad_to_deg, rad_to_hz

__all__ = [
    "phase_crossing",
    "phase_lead_peak",
    "cglp_gain_variation",
    "cglp_low_frequency_lag",
    "cglp_peak_above_crossover",
    "design_crossover_near",
    "shaping_reduces_third_harmonic",
    "shaping_preserves_crossover_phase",
    "shaping_lags_below",
]


def phase_crossing(cg: CgLp, phase: float, omega: NDArray, shaping: ct.LTI | None = None
                   ) -> float:
    """First frequency on ``omega`` [rad/s] where the first-harmonic phase equals ``phase``."""
    x = first_crossing(lambda w: np.angle(cg.hosidf(w, 1, shaping)), omega, level=phase)
    if x is None:
        raise ValueError(f"the first-harmonic phase never reaches {rad_to_deg(phase):.3f} deg "
                         f"on omega in [{omega[0]:.4g}, {omega[-1]:.4g}] rad/s")
    return x


def phase_lead_peak(cg: CgLp, omega: NDArray, shaping: ct.LTI | None = None
                    ) -> tuple[float, float]:
    """(frequency [rad/s], phase [rad]) of the largest first-harmonic phase lead on ``omega``."""
    ph = np.angle(cg.hosidf(omega, 1, shaping))
    i = int(np.argmax(ph))
    return float(omega[i]), float(ph[i])


def cglp_gain_variation(designs: Mapping[float, CgLp], omega: NDArray) -> ResultRow:
    """Claim (Sec. IV-A): first-harmonic gain varies about -1 to 2 dB, more with more lead.

    Holds when every design's ``|H_1|`` stays within [-1, +2] dB on ``omega``
    and the spread (max - min) grows strictly with the phase lead.
    """
    parts, spreads, ok = [], [], True
    for phi in sorted(designs):
        g = mag_to_db(designs[phi].hosidf(omega))
        ok &= bool(g.min() >= -1.0 and g.max() <= 2.0)
        spreads.append(g.max() - g.min())
        parts.append(f"{phi:g} deg: {g.min():+.2f}..{g.max():+.2f} dB")
    ok &= bool(np.all(np.diff(spreads) > 0))
    return claim("cglp_gain_variation_-1_to_2_db", ok, "; ".join(parts))


def cglp_low_frequency_lag(designs: Mapping[float, CgLp], crossovers: Mapping[float, float],
                           omega: NDArray) -> ResultRow:
    """Claim (Sec. IV-A): below the lead frequency the added phase lag is under 3 deg.

    The largest lag of ``H_1`` on ``omega`` below each design's crossover must be < 3 deg.
    """
    parts, ok = [], True
    for phi in sorted(designs):
        w = omega[omega < crossovers[phi]]
        lag = -rad_to_deg(np.angle(designs[phi].hosidf(w))).min()
        ok &= bool(lag < 3.0)
        parts.append(f"{phi:g} deg: max lag {lag:.2f} deg")
    return claim("cglp_lag_below_under_3_deg", ok, "; ".join(parts))


def cglp_peak_above_crossover(designs: Mapping[float, CgLp], crossovers: Mapping[float, float],
                              omega: NDArray) -> ResultRow:
    """Claim (Sec. IV-A): the peak phase-lead frequency lies above the targeted crossover."""
    parts, ok = [], True
    for phi in sorted(designs):
        w_pk, ph_pk = phase_lead_peak(designs[phi], omega)
        ok &= bool(w_pk > crossovers[phi])
        parts.append(f"{phi:g} deg: peak {rad_to_deg(ph_pk):.2f} deg at {rad_to_hz(w_pk):.1f} Hz"
                     f" > crossover {rad_to_hz(crossovers[phi]):.1f} Hz")
    return claim("cglp_peak_above_crossover", ok, "; ".join(parts))


def design_crossover_near(crossovers: Mapping[int, float], reference: Mapping[int, float],
                          rtol: float, label: str) -> ResultRow:
    """Each design crossover within ``rtol`` of the paper's crossover of the same case."""
    parts, ok = [], True
    for k in sorted(crossovers):
        rel = crossovers[k] / reference[k] - 1.0
        ok &= bool(abs(rel) <= rtol)
        parts.append(f"case {k}: {rad_to_hz(crossovers[k]):.1f} vs {rad_to_hz(reference[k]):.1f}"
                     f" Hz ({100 * rel:+.1f} %)")
    return claim(f"design_crossover_within_{100 * rtol:g}pct_of_{label}", ok, "; ".join(parts))


def shaping_reduces_third_harmonic(cg: CgLp, shaping: ct.LTI, omega: NDArray, case: int,
                                   min_mean_db: float = 3.0) -> ResultRow:
    """Claim (Sec. IV-C): C_s substantially reduces the third harmonic below 200 Hz.

    ``omega`` is the band below 200 Hz. Holds when ``|H_3|`` with C_s is below
    ``|H_3|`` without at every frequency of the band and the mean reduction in
    dB over the band is at least ``min_mean_db`` (3 dB: amplitude down by a
    factor sqrt(2) on average).
    """
    red = mag_to_db(cg.hosidf(omega, 3)) - mag_to_db(cg.hosidf(omega, 3, shaping))
    ok = bool(red.min() > 0 and red.mean() >= min_mean_db)
    return claim("shaping_reduces_third_harmonic_below_200hz", ok,
                 f"|H_3| reduction over {rad_to_hz(omega[0]):.0f}-{rad_to_hz(omega[-1]):.0f} Hz:"
                 f" mean {red.mean():.2f} dB, min {red.min():.2f} dB, max {red.max():.2f} dB",
                 case=case)


def shaping_preserves_crossover_phase(cg: CgLp, shaping: ct.LTI, omega_c: float, case: int,
                                      atol: float) -> ResultRow:
    """Claim (Sec. IV-C): C_s keeps the phase lead at the crossover within ``atol`` [rad]."""
    w = np.array([omega_c])
    p0 = float(np.angle(cg.hosidf(w)[0]))
    p1 = float(np.angle(cg.hosidf(w, 1, shaping)[0]))
    return claim("shaping_preserves_crossover_phase", abs(p1 - p0) <= atol,
                 f"H_1 phase at {rad_to_hz(omega_c):.1f} Hz: {rad_to_deg(p0):.2f} deg without, "
                 f"{rad_to_deg(p1):.2f} deg with C_s (change {rad_to_deg(p1 - p0):+.2f} deg, "
                 f"allowed {rad_to_deg(atol):.1f})", case=case)


def shaping_lags_below(shaping: ct.LTI, omega: NDArray, case: int) -> ResultRow:
    """Claim (Sec. IV-C): C_s introduces a phase lag below 200 Hz (``omega`` that band)."""
    ph = rad_to_deg(np.angle(frequency_response(shaping, omega)))
    return claim("shaping_lag_below_200hz", bool(ph.max() < 0), f"C_s phase over "
                 f"{rad_to_hz(omega[0]):.0f}-{rad_to_hz(omega[-1]):.0f} Hz: {ph.max():.2f} to "
                 f"{ph.min():.2f} deg", case=case)
