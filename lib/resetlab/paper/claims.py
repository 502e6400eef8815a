"""The paper's claims, each checked by code with a verdict and its numbers.

Frequency-domain claims (Sec. II-V) and the time-domain and experimental
ones (multiple resets at 80 Hz, Sec. IV-B/C and Fig. 6; the RMS errors of
Table VII, Sec. V-B; the order of the measured crossovers of Cases 4 and 5,
Table VI). Each criterion reads the paper's words as strictly as they are
written: a word with no number ("about", "slightly", "most", "comparable",
"negligible", "consistent") gets a stated number, fixed from the word and
the paper's own rounding or tolerances, never from the model's result; the
same criterion is applied to the model and, where the paper prints the data,
to the paper's own numbers. Every function returns a
:func:`resetlab.paper.results.claim` row (value 1 when the claim holds, 0
when it does not) whose note states the numbers behind the verdict and the
threshold. ``expected/README.md`` lists the paper's statements section by
section with the claim that checks each, and why each threshold is what it is.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..cglp import CgLp
from ..lti import evaluate
from ..signals import log_share
from ..units import mag_to_db, rad_to_deg, rad_to_hz
from .results import ResultRow, claim

__all__ = [
    "cglp_gain_variation",
    "cglp_low_frequency_lag",
    "cglp_peak_above_crossover",
    "cglp_peak_lead_exceeds",
    "cglp_third_harmonic_peak_in_lead_region",
    "third_harmonic_grows_with_lead",
    "design_crossover_near",
    "shaping_reduces_third_harmonic",
    "shaping_preserves_crossover_phase",
    "shaping_lags_below",
    "shaping_keeps_high_frequencies",
    "crossover_grows_with_lead",
    "increase_about",
    "above_case1",
    "above_frequency",
    "margins_held",
    "pm_below_without_cglp",
    "pm_shortfall_slight",
    "sensitivity_excess_in_band",
    "sensitivity_excess_largest_for",
    "sensitivity_back_near",
    "sensitivity_excess_mitigated",
    "sensitivity_lower_most_band",
    "sensitivity_peak_below",
    "harmonics_comparable",
    "plant_collocated",
    "plant_phase_lag_below_resonance",
    "plant_higher_modes_above",
    "nrc_suppresses_resonance",
    "nrc_does_not_amplify_mode",
    "nyquist_multiple",
    "nyquist_about",
    "share_within",
    "resets_above_two",
    "resets_exactly_two",
    "fundamental_not_degraded",
    "rms_below_baseline",
    "rms_lower_with_lead",
    "shaping_lowers_rms",
    "tracking_difference_negligible",
    "crossover_order",
    "base_linear_loops_stable",
    "recalibration_reproduces_stored_cells",
    "table_vi_mostly_within",
    "design_crossover_near_table_iii",
    "shaping_keeps_crossover_phase",
]


# -- CgLp and shaping-filter claims (Sec. IV-A, IV-B, IV-C) ----------------------------------

def cglp_gain_variation(designs: Mapping[float, CgLp], omega: NDArray, dip_db: float = -1.0,
                        rise_db: float = 2.0, about_db: float = 0.5, min_db: float = 0.1,
                        span: float = 10.0) -> ResultRow:
    """Claim (Sec. IV-A): around the lead frequency ``|H_1|`` dips, then rises, by -1 to 2 dB.

    The paper: "a small gain dip followed by a rise, with fluctuations of approximately -1 to 2
    dB; a larger phase lead increases the gain variation". Holds when, on ``omega``, for every
    design: the minimum of ``|H_1|`` lies below ``-min_db`` and the maximum above ``+min_db``
    (0.1 dB, the paper's printed resolution of a gain: a dip and a rise, not a flat 0 dB), the
    minimum at a lower frequency than the maximum (dip, then rise), both within a factor
    ``span`` (10: a decade) of the design's peak-phase-lead frequency ("around the phase lead
    frequency"); the dip's depth, the rise's height and the spread (max - min) grow strictly
    with the lead; and the largest-lead design's dip and rise are "approximately" ``dip_db`` and
    ``rise_db`` (-1 and +2 dB): within ``about_db`` (0.5 dB, the rounding to whole dB that the
    printed "-1 to 2 dB" implies).

    Parameters
    ----------
    designs : mapping of float to CgLp
        Phase lead [deg] -> the CgLp designed for it.
    omega : ndarray
        Increasing frequencies [rad/s].
    dip_db : float
        The dip the largest-lead design shows "approximately" [dB].
    rise_db : float
        The rise it shows "approximately" [dB].
    about_db : float
        What "approximately" allows on each [dB].
    min_db : float
        The least dip and rise of every design (below, the gain is flat) [dB].
    span : float
        The largest factor between the dip's or the rise's frequency and the design's
        peak-phase-lead frequency [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, dips, rises, spreads, ok = [], [], [], [], True
    for phi in sorted(designs):
        h1 = designs[phi].hosidf(omega)
        g = mag_to_db(np.abs(h1))
        w_pk = omega[int(np.argmax(np.angle(h1)))]
        i_lo, i_hi = int(np.argmin(g)), int(np.argmax(g))
        near = all(abs(np.log(omega[i] / w_pk)) <= np.log(span) for i in (i_lo, i_hi))
        ok &= bool(g[i_lo] < -min_db and g[i_hi] > min_db and i_lo < i_hi and near)
        dips.append(-g[i_lo])
        rises.append(g[i_hi])
        spreads.append(g[i_hi] - g[i_lo])
        parts.append(f"{phi:g} deg: dip {g[i_lo]:+.2f} dB at {rad_to_hz(omega[i_lo]):.0f} Hz, rise "
                     f"{g[i_hi]:+.2f} dB at {rad_to_hz(omega[i_hi]):.0f} Hz (peak lead at "
                     f"{rad_to_hz(w_pk):.0f} Hz)")
    for x in (dips, rises, spreads):
        ok &= bool(np.all(np.diff(x) > 0))
    ok &= bool(abs(-dips[-1] - dip_db) <= about_db and abs(rises[-1] - rise_db) <= about_db)
    return claim("cglp_gain_variation_-1_to_2_db", ok, "; ".join(parts) + (
        f" (required: dip then rise, each beyond {min_db:g} dB, within a factor {span:g} of the "
        f"peak-lead frequency, growing with the lead; the largest lead's within {about_db:g} dB "
        f"of {dip_db:+g} and {rise_db:+g} dB)"))


def cglp_low_frequency_lag(designs: Mapping[float, CgLp], crossovers: Mapping[float, float],
                           omega: NDArray) -> ResultRow:
    """Claim (Sec. IV-A): below the lead frequency the added phase lag is under 3 deg.

    The largest lag of ``H_1`` on ``omega`` below each design's crossover must be < 3 deg.

    Parameters
    ----------
    designs : mapping of float to CgLp
        Phase lead [deg] -> the CgLp designed for it.
    crossovers : mapping of float to float
        Phase lead [deg] -> the design's crossover [rad/s].
    omega : ndarray
        Increasing frequencies [rad/s].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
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
    """Claim (Sec. IV-A): the peak phase-lead frequency lies above the targeted crossover.

    Parameters
    ----------
    designs : mapping of float to CgLp
        Phase lead [deg] -> the CgLp designed for it.
    crossovers : mapping of float to float
        Phase lead [deg] -> the targeted crossover of the design [rad/s].
    omega : ndarray
        Increasing frequencies [rad/s].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for phi in sorted(designs):
        w_pk, ph_pk = designs[phi].phase_lead_peak(omega)
        ok &= bool(w_pk > crossovers[phi])
        parts.append(f"{phi:g} deg: peak {rad_to_deg(ph_pk):.2f} deg at {rad_to_hz(w_pk):.1f} Hz"
                     f" > crossover {rad_to_hz(crossovers[phi]):.1f} Hz")
    return claim("cglp_peak_above_crossover", ok, "; ".join(parts))


def cglp_peak_lead_exceeds(designs: Mapping[float, CgLp], omega: NDArray) -> ResultRow:
    """Claim (Sec. IV-A): "CgLp can provide a phase lead exceeding the required value".

    ``designs`` maps the required phase lead phi_l [deg] -> CgLp. Holds when every design's
    largest first-harmonic phase on ``omega`` is strictly above its phi_l.

    Parameters
    ----------
    designs : mapping of float to CgLp
        Required phase lead phi_l [deg] -> the CgLp designed for it.
    omega : ndarray
        Increasing frequencies [rad/s].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for phi in sorted(designs):
        w_pk, ph_pk = designs[phi].phase_lead_peak(omega)
        ok &= bool(rad_to_deg(ph_pk) > phi)
        parts.append(f"{phi:g} deg: peak {rad_to_deg(ph_pk):.2f} deg at {rad_to_hz(w_pk):.0f} Hz"
                     f" ({rad_to_deg(ph_pk) - phi:+.2f} deg)")
    return claim("cglp_peak_lead_exceeds_phi_l", ok, "; ".join(parts))


def cglp_third_harmonic_peak_in_lead_region(designs: Mapping[float, CgLp], omega: NDArray
                                            ) -> ResultRow:
    """Claim (Sec. IV-A): "higher-order harmonics become pronounced near the phase lead region".

    The phase lead region of a design is read as the frequencies of ``omega`` where its
    first-harmonic phase lead is at least half its peak (the full width at half maximum of
    the lead bump). Holds when every design's ``|H_3|`` peaks inside that region.

    Parameters
    ----------
    designs : mapping of float to CgLp
        Phase lead [deg] -> the CgLp designed for it.
    omega : ndarray
        Increasing frequencies [rad/s].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for phi in sorted(designs):
        cg = designs[phi]
        ph = np.angle(cg.hosidf(omega))
        region = omega[ph >= 0.5 * ph.max()]
        w3 = omega[int(np.argmax(np.abs(cg.hosidf(omega, 3))))]
        ok &= bool(region.min() <= w3 <= region.max())
        parts.append(f"{phi:g} deg: |H_3| peaks at {rad_to_hz(w3):.0f} Hz, lead >= half its peak "
                     f"over {rad_to_hz(region.min()):.0f}-{rad_to_hz(region.max()):.0f} Hz")
    return claim("cglp_third_harmonic_peaks_in_lead_region", ok, "; ".join(parts))


def third_harmonic_grows_with_lead(designs: Mapping[float, CgLp], omega: NDArray) -> ResultRow:
    """Claim (Sec. IV-B): a larger CgLp phase lead gives a larger ``|H_3|`` at every frequency.

    The paper: "increasing the CgLp phase lead amplifies higher-order harmonics across the
    frequency range (Fig. 3)". Holds when, for designs ordered by phase lead, ``|H_3|`` of each
    design is strictly above that of the design with the next smaller lead at every frequency of
    ``omega`` (Fig. 3's range).

    Parameters
    ----------
    designs : mapping of float to CgLp
        Phase lead [deg] -> the CgLp designed for it.
    omega : ndarray
        Increasing frequencies [rad/s] (Fig. 3's range).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    leads = sorted(designs)
    parts, ok = [], True
    for a, b in zip(leads[:-1], leads[1:], strict=True):
        ratio = mag_to_db(np.abs(designs[b].hosidf(omega, 3)) / np.abs(designs[a].hosidf(omega, 3)))
        share = float(np.mean(ratio > 0))
        ok &= bool(np.all(ratio > 0))
        parts.append(f"{b:g} over {a:g} deg: {ratio.min():+.2f} to {ratio.max():+.2f} dB, "
                     f"above at {100 * share:.0f} % of the points")
    return claim("third_harmonic_grows_with_lead", ok, "; ".join(parts) + (
        f" ({rad_to_hz(omega[0]):g}-{rad_to_hz(omega[-1]):g} Hz; required: above everywhere)"))


def design_crossover_near(crossovers: Mapping[int, float], reference: Mapping[int, float],
                          rtol: float, label: str) -> ResultRow:
    """Each design crossover within ``rtol`` of the paper's crossover of the same case.

    Parameters
    ----------
    crossovers : mapping of int to float
        Case -> the design's crossover [rad/s].
    reference : mapping of int to float
        Case -> the paper's crossover [rad/s], the cases of ``crossovers`` at least.
    rtol : float
        The allowed relative difference [-].
    label : str
        Suffix of the claim's id: the reference (``table_iii_omega_b``).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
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

    Parameters
    ----------
    cg : CgLp
        The case's CgLp.
    shaping : control.LTI
        Its shaping filter ``C_s``.
    omega : ndarray
        The band below 200 Hz [rad/s].
    case : int
        The case number (the row's case).
    min_mean_db : float
        The least mean reduction over the band [dB].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    red = mag_to_db(cg.hosidf(omega, 3)) - mag_to_db(cg.hosidf(omega, 3, shaping))
    ok = bool(red.min() > 0 and red.mean() >= min_mean_db)
    return claim("shaping_reduces_third_harmonic_below_200hz", ok,
                 f"|H_3| reduction over {rad_to_hz(omega[0]):.0f}-{rad_to_hz(omega[-1]):.0f} Hz:"
                 f" mean {red.mean():.2f} dB, min {red.min():.2f} dB, max {red.max():.2f} dB",
                 case=case)


def shaping_preserves_crossover_phase(cg: CgLp, shaping: ct.LTI, omega_c: float, case: int,
                                      atol: float) -> ResultRow:
    """Claim (Sec. IV-C): C_s keeps the phase lead at the crossover within ``atol`` [rad].

    Parameters
    ----------
    cg : CgLp
        The case's CgLp.
    shaping : control.LTI
        Its shaping filter ``C_s``.
    omega_c : float
        The crossover [rad/s].
    case : int
        The case number (the row's case).
    atol : float
        The largest change of the first-harmonic phase allowed [rad].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    w = np.array([omega_c])
    p0 = float(np.angle(cg.hosidf(w)[0]))
    p1 = float(np.angle(cg.hosidf(w, 1, shaping)[0]))
    return claim("shaping_preserves_crossover_phase", abs(p1 - p0) <= atol,
                 f"H_1 phase at {rad_to_hz(omega_c):.1f} Hz: {rad_to_deg(p0):.2f} deg without, "
                 f"{rad_to_deg(p1):.2f} deg with C_s (change {rad_to_deg(p1 - p0):+.2f} deg, "
                 f"allowed {rad_to_deg(atol):.1f})", case=case)


def shaping_lags_below(shaping: ct.LTI, omega: NDArray, case: int) -> ResultRow:
    """Claim (Sec. IV-C): C_s introduces a phase lag below 200 Hz (``omega`` that band).

    Parameters
    ----------
    shaping : control.LTI
        The shaping filter ``C_s``.
    omega : ndarray
        The band below 200 Hz [rad/s]; the phase must be < 0 at every frequency of it.
    case : int
        The case number (the row's case).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    ph = rad_to_deg(np.angle(evaluate(shaping, omega)))
    return claim("shaping_lag_below_200hz", bool(ph.max() < 0), f"C_s phase over "
                 f"{rad_to_hz(omega[0]):.0f}-{rad_to_hz(omega[-1]):.0f} Hz: {ph.max():.2f} to "
                 f"{ph.min():.2f} deg", case=case)


def shaping_keeps_high_frequencies(cg: CgLp, shaping: ct.LTI, omega: NDArray, case: int,
                                   max_gain_db: float = 0.1, max_phase_deg: float = 2.0
                                   ) -> ResultRow:
    """Claim (Sec. IV-C): the shaping filter avoids "unintended changes at higher frequencies".

    ``omega`` is the band above the shaping interval (from omega_H = 800 Hz up). Holds when,
    at every frequency of it, the first harmonic ``H_1`` of the CgLp with C_s differs from the
    one without by at most ``max_gain_db`` in gain (0.1 dB, the resolution at which the paper
    prints the gain margin, which is set there) and ``max_phase_deg`` in phase (2 deg, the
    allowance by which :func:`shaping_keeps_crossover_phase` reads "preserving" the phase).

    Parameters
    ----------
    cg : CgLp
        The case's CgLp.
    shaping : control.LTI
        Its shaping filter ``C_s``.
    omega : ndarray
        The band above the shaping interval [rad/s] (its lower end names the claim, in Hz).
    case : int
        The case number (the row's case).
    max_gain_db : float
        The largest gain difference allowed [dB].
    max_phase_deg : float
        The largest phase difference allowed [deg].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    h0, h1 = cg.hosidf(omega), cg.hosidf(omega, 1, shaping)
    dg = mag_to_db(np.abs(h1) / np.abs(h0))
    dp = rad_to_deg(np.angle(h1 / h0))
    g, p = float(np.max(np.abs(dg))), float(np.max(np.abs(dp)))
    lo = int(round(float(rad_to_hz(omega[0]))))
    return claim(f"shaping_keeps_h1_above_{lo}hz", g <= max_gain_db and p <= max_phase_deg,
                 f"H_1 with C_s minus without over {lo}-{rad_to_hz(omega[-1]):.0f} Hz: gain "
                 f"{dg.min():+.3f} to {dg.max():+.3f} dB, phase {dp.min():+.2f} to {dp.max():+.2f}"
                 f" deg (allowed {max_gain_db:g} dB, {max_phase_deg:g} deg)", case=case)


# -- loop claims (Sec. IV-A, IV-B, V-A) ----------------------------------------------------

def crossover_grows_with_lead(omega_b: Mapping[int, float], label: str) -> ResultRow:
    """Claim: omega_b grows with the phase lead over Cases 1-5 (strictly increasing).

    Parameters
    ----------
    omega_b : mapping of int to float
        Case -> crossover [rad/s]; all of Cases 1-5 are needed for the claim to hold.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    ks = [k for k in (1, 2, 3, 4, 5) if k in omega_b]
    vals = [omega_b[k] for k in ks]
    ok = bool(len(ks) == 5 and np.all(np.diff(vals) > 0))
    return claim(f"omega_b_grows_with_lead_{label}", ok, ", ".join(
        f"case {k}: {rad_to_hz(v):.1f} Hz" for k, v in zip(ks, vals, strict=True)))


#: Relative accuracy of one crossover cell of the model: the largest difference the paper's
#: own simulated (Table III) and experimental (Table VI) omega_b show for one case (1.8 %).
CELL_RTOL = 0.018


def increase_about(values: Mapping[int, float], quantity: str, stated_hz: float, case: int,
                   label: str, paper_hz: tuple[float, float], rounding_hz: float = 0.5,
                   cell_rtol: float = CELL_RTOL) -> ResultRow:
    """Claim: ``values[case] - values[1]`` is "about" ``stated_hz`` [Hz].

    ``values`` maps case -> frequency [rad/s]; ``paper_hz`` is the paper's own value of the
    two cells, (Case 1, Case ``case``) [Hz]. "About" allows what the paper's rounding and the
    model's accuracy on the two cells allow, no more: ``rounding_hz`` (0.5 Hz when the paper
    rounds the difference of its table to whole Hz, e.g. 54.7 -> "55"; 2.5 Hz for a figure
    rounded to 5 Hz, e.g. 63.8 -> "65") plus ``cell_rtol`` (1.8 %: ``CELL_RTOL``) of each
    cell, the two combined in quadrature as independent errors of the two cells::

        |increase - stated| <= rounding_hz + cell_rtol * hypot(paper_hz[0], paper_hz[1])

    Parameters
    ----------
    values : mapping of int to float
        Case -> frequency [rad/s], Case 1 and ``case`` included.
    quantity : str
        The quantity's name (``omega_b``, ``omega_c``), for the claim's id.
    stated_hz : float
        The increase the paper states [Hz].
    case : int
        The case whose increase over Case 1 is checked.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    paper_hz : (float, float)
        The paper's own values of the two cells, (Case 1, Case ``case``) [Hz].
    rounding_hz : float
        What the paper's rounding of the stated increase allows [Hz].
    cell_rtol : float
        The model's relative accuracy on one cell [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    inc = float(rad_to_hz(values[case] - values[1]))
    tol = rounding_hz + cell_rtol * float(np.hypot(*paper_hz))
    ok = bool(abs(inc - stated_hz) <= tol)
    return claim(f"{quantity}_increase_about_{stated_hz:g}hz_{label}", ok,
                 f"case {case} - case 1: {inc:+.1f} Hz (paper: about {stated_hz:g} Hz, its table "
                 f"{paper_hz[1] - paper_hz[0]:+.1f} Hz; allowed {stated_hz - tol:.1f}-"
                 f"{stated_hz + tol:.1f} Hz: rounding {rounding_hz:g} Hz + {100 * cell_rtol:g} % "
                 "of each cell in quadrature)", case=case)


def above_case1(values: Mapping[int, float], quantity: str, label: str,
                cases: Sequence[int] = (2, 3, 4, 5, 6, 7)) -> ResultRow:
    """Claim (Sec. V-A): every reset case's ``quantity`` is above the linear baseline's.

    ``values`` maps case -> frequency [rad/s] (omega_b: "designed to increase the open-loop
    crossover frequency relative to the baseline linear case"; omega_c: "the reset-based
    designs extend the bandwidth further"). Holds when each case of ``cases`` is strictly
    above Case 1.

    Parameters
    ----------
    values : mapping of int to float
        Case -> frequency [rad/s], Case 1 and ``cases`` included.
    quantity : str
        The quantity's name (``omega_b``, ``omega_c``), for the claim's id.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    cases : sequence of int
        The reset cases compared with Case 1.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    base = float(rad_to_hz(values[1]))
    diff = {k: float(rad_to_hz(values[k])) - base for k in cases}
    return claim(f"{quantity}_above_case1_{label}", all(d > 0 for d in diff.values()),
                 f"case 1: {base:.1f} Hz; " + ", ".join(f"case {k}: {d:+.1f} Hz"
                                                       for k, d in diff.items()))


def above_frequency(values: Mapping[int, float], quantity: str, f_hz: float, label: str
                    ) -> ResultRow:
    """Claim (Sec. V-A): bandwidths "beyond the first dominant resonance" (``f_hz``, 710 Hz).

    ``values`` maps case -> frequency [rad/s]. Holds when every case is strictly above ``f_hz``.

    Parameters
    ----------
    values : mapping of int to float
        Case -> frequency [rad/s].
    quantity : str
        The quantity's name (``omega_c``), for the claim's id.
    f_hz : float
        The frequency every case must exceed [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    hz = {k: float(rad_to_hz(v)) for k, v in sorted(values.items())}
    return claim(f"{quantity}_above_{f_hz:g}hz_{label}", all(v > f_hz for v in hz.values()),
                 ", ".join(f"case {k}: {v:.1f} Hz" for k, v in hz.items())
                 + f" (required: above {f_hz:g} Hz)")


def _printed(margin) -> tuple[float, float]:
    """(PM [deg], GM [dB]) of a LoopMargins, rounded to the paper's 0.1 deg and 0.1 dB."""
    return (round(float(rad_to_deg(margin.phase_margin)), 1),
            round(float(mag_to_db(margin.gain_margin)), 1))


def margins_held(margins: Mapping[int, object], label: str, pm_deg: float = 60.0,
                 gm_db: float = 6.0) -> ResultRow:
    """Claim: every case keeps PM >= 60 deg and GM >= 6 dB, the bound as the paper states it.

    ``margins`` maps case -> :class:`resetlab.loop.LoopMargins`. Margins are
    rounded to the paper's printed resolution (0.1 deg, 0.1 dB) before the
    comparison, as the paper's own statement is about its printed values; no
    model tolerance is added (the cells' tolerances are checked by their own rows).

    Parameters
    ----------
    margins : mapping of int to LoopMargins
        Case -> its :class:`resetlab.margins.LoopMargins`.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    pm_deg : float
        The least phase margin [deg].
    gm_db : float
        The least gain margin [dB].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for k in sorted(margins):
        pm, gm = _printed(margins[k])
        ok &= bool(pm >= pm_deg and gm >= gm_db)
        parts.append(f"case {k}: PM {pm:.1f} deg, GM {gm:.1f} dB")
    return claim(f"margins_held_{label}", ok,
                 "; ".join(parts) + f" (required PM >= {pm_deg:g} deg, GM >= {gm_db:g} dB)")


def pm_below_without_cglp(margins: Mapping[int, object], label: str, pm_deg: float = 60.0
                          ) -> ResultRow:
    """Claim (Sec. IV-A, V-A): without its CgLp a reset case's loop lacks phase margin.

    ``margins`` maps case -> LoopMargins of the case's loop with the reset element and
    ``k_c C_l`` removed (the same ``C_t``). Holds when every case's PM, rounded to 0.1 deg,
    is below ``pm_deg`` (60 deg): the "insufficient phase margin" / "phase-margin shortfall".

    Parameters
    ----------
    margins : mapping of int to LoopMargins
        Case -> the margins of its loop without the CgLp.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    pm_deg : float
        The phase margin every case must fall short of [deg].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    pms = {k: _printed(m)[0] for k, m in sorted(margins.items())}
    return claim(f"pm_below_{pm_deg:g}deg_without_cglp_{label}",
                 all(p < pm_deg for p in pms.values()),
                 ", ".join(f"case {k}: PM {p:.1f} deg" for k, p in pms.items())
                 + f" without the CgLp (required: below {pm_deg:g} deg)")


def pm_shortfall_slight(margins: Mapping[int, object], label: str, pm_deg: float = 60.0,
                        max_shortfall_deg: float = 10.0) -> ResultRow:
    """Claim (Sec. IV-A): without the CgLp the tuned loops have "slightly insufficient" PM.

    As :func:`pm_below_without_cglp`, and "slightly": each case's shortfall ``pm_deg - PM``
    (PM rounded to 0.1 deg) is above 0 and at most ``max_shortfall_deg`` (10 deg, a sixth of
    the 60 deg requirement: a larger shortfall is not slight).

    Parameters
    ----------
    margins : mapping of int to LoopMargins
        Case -> the margins of its loop without the CgLp.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    pm_deg : float
        The required phase margin [deg].
    max_shortfall_deg : float
        The largest shortfall that is still "slight" [deg].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    short = {k: pm_deg - _printed(m)[0] for k, m in sorted(margins.items())}
    ok = all(0 < s <= max_shortfall_deg for s in short.values())
    return claim(f"pm_shortfall_within_{max_shortfall_deg:g}deg_without_cglp_{label}", ok,
                 ", ".join(f"case {k}: {s:.1f} deg short" for k, s in short.items())
                 + f" of {pm_deg:g} deg without the CgLp (required: 0 < shortfall <= "
                 f"{max_shortfall_deg:g} deg)")


def _band(f_hz: NDArray, band_hz: tuple[float, float]) -> NDArray:
    return (f_hz >= band_hz[0]) & (f_hz <= band_hz[1])


def _excess(s_mag: Mapping[int, NDArray], k: int, band: NDArray) -> NDArray:
    """|S| of case ``k`` over Case 1's in ``band`` [dB]."""
    return mag_to_db(s_mag[k][band]) - mag_to_db(s_mag[1][band])


def _excess_parts(s_mag, f_hz, cases, band_hz, min_share) -> tuple[bool, dict, list]:
    band = _band(f_hz, band_hz)
    ok, peaks, parts = True, {}, []
    for k in cases:
        ex = _excess(s_mag, k, band)
        share = log_share(ex > 0, f_hz[band])
        ok &= share > min_share
        peaks[k] = float(ex.max())
        parts.append(f"case {k}: above case 1 over {100 * share:.0f} % of the band, max "
                     f"{ex.max():+.2f} dB at {f_hz[band][np.argmax(ex)]:.0f} Hz")
    return ok, peaks, parts


def sensitivity_excess_in_band(s_mag: Mapping[int, NDArray], f_hz: NDArray, cases: tuple,
                               band_hz: tuple[float, float], label: str, min_share: float = 0.5
                               ) -> ResultRow:
    """Claim (Sec. V-A): "sensitivity increases in the 80-160 Hz band" for ``cases`` (4, 5).

    ``s_mag`` maps case -> |S_er| on the increasing Hz grid ``f_hz``. Holds when every case
    of ``cases`` is above Case 1 over more than ``min_share`` (half) of ``band_hz``, measured
    on a logarithmic frequency axis: the band as a whole, not one point of it.

    Parameters
    ----------
    s_mag : mapping of int to ndarray
        Case -> ``|S_er|`` (a magnitude, not dB) on ``f_hz``, Case 1 included.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    cases : tuple of int
        The cases that must be above Case 1.
    band_hz : (float, float)
        The band, inclusive [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    min_share : float
        The share of the band (log frequency) that must be above Case 1 [-], exclusive.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    ok, _, parts = _excess_parts(s_mag, f_hz, cases, band_hz, min_share)
    return claim(f"sensitivity_above_case1_{band_hz[0]:g}_{band_hz[1]:g}hz_{label}", ok,
                 "; ".join(parts) + f" (required: above over more than {100 * min_share:g} %)")


def sensitivity_excess_largest_for(s_mag: Mapping[int, NDArray], f_hz: NDArray, cases: tuple,
                                   others: tuple, band_hz: tuple[float, float], label: str,
                                   min_share: float = 0.5) -> ResultRow:
    """Claim (Sec. IV-B): the 15 and 20 deg designs' sensitivity exceeds Case 1's most in band.

    The paper: "for the higher phase-lead designs, particularly 15 and 20 deg, the
    sensitivity exceeds that of the linear baseline in the 80-160 Hz range".

    As :func:`sensitivity_excess_in_band` for ``cases`` (4, 5: 15 and 20 deg), and
    "particularly": the smallest peak excess over Case 1 in the band among ``cases`` is
    strictly larger than the largest among ``others`` (2, 3: 5 and 10 deg).

    Parameters
    ----------
    s_mag : mapping of int to ndarray
        Case -> ``|S_er|`` (a magnitude, not dB) on ``f_hz``, Case 1 included.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    cases : tuple of int
        The cases that must be above Case 1 (4, 5).
    others : tuple of int
        The cases whose excess must be smaller (2, 3).
    band_hz : (float, float)
        The band, inclusive [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    min_share : float
        The share of the band (log frequency) each of ``cases`` must be above Case 1 [-],
        exclusive.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    ok, peaks, parts = _excess_parts(s_mag, f_hz, cases, band_hz, min_share)
    band = _band(f_hz, band_hz)
    other = {k: float(_excess(s_mag, k, band).max()) for k in others}
    ok &= bool(min(peaks.values()) > max(other.values()))
    parts += [f"case {k}: max {v:+.2f} dB" for k, v in other.items()]
    ids = "_".join(str(k) for k in cases)
    return claim(f"sensitivity_above_case1_{band_hz[0]:g}_{band_hz[1]:g}hz_largest_for_cases_"
                 f"{ids}_{label}", ok, "; ".join(parts) + (
                     f" (required: cases {', '.join(map(str, cases))} above over more than "
                     f"{100 * min_share:g} % of the band, their max excess above that of cases "
                     f"{', '.join(map(str, others))})"))


def _twin_excess(s_mag, f_hz, pairs, band_hz) -> list[tuple[int, int, float, float]]:
    band = _band(f_hz, band_hz)
    return [(k, twin, float(_excess(s_mag, k, band).max()),
             float(_excess(s_mag, twin, band).max())) for k, twin in pairs.items()]


def sensitivity_back_near(s_mag: Mapping[int, NDArray], f_hz: NDArray, pairs: Mapping[int, int],
                          band_hz: tuple[float, float], label: str, max_fraction: float = 1 / 3
                          ) -> ResultRow:
    """Claim (Sec. IV-C): C_s brings the 80-160 Hz sensitivity back near the baseline's.

    The paper: the elevated sensitivity "is reduced to approximately the baseline linear
    level".

    ``pairs`` maps a shaped case to its unshaped twin (6 -> 4, 7 -> 5). With the excess of a
    case the largest dB difference to Case 1 in ``band_hz``, holds when each twin has an
    excess (> 0) and the shaped case keeps at most ``max_fraction`` (a third) of it
    (``max(excess, 0) <= excess_twin / 3``): at least twice as much of the excess removed as
    left, i.e. the shaped curve at least twice as close to the baseline as to its twin.

    Parameters
    ----------
    s_mag : mapping of int to ndarray
        Case -> ``|S_er|`` (a magnitude, not dB) on ``f_hz``, Case 1 included.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    pairs : mapping of int to int
        Shaped case -> its unshaped twin (same CgLp and ``C_t``, no ``C_s``): 6 -> 4, 7 -> 5.
    band_hz : (float, float)
        The band, inclusive [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    max_fraction : float
        The largest share of its twin's excess a shaped case may keep [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for k, twin, ex_k, ex_t in _twin_excess(s_mag, f_hz, pairs, band_hz):
        ok &= bool(ex_t > 0 and max(ex_k, 0.0) <= max_fraction * ex_t)
        parts.append(f"case {k}: max {ex_k:+.2f} dB over case 1 (case {twin}: {ex_t:+.2f} dB; "
                     f"allowed {max_fraction * max(ex_t, 0.0):+.2f} dB)")
    return claim(f"shaping_brings_sensitivity_back_{label}", ok,
                 "; ".join(parts) + f" (required: at most {max_fraction:.3g} of the twin's excess)")


def sensitivity_excess_mitigated(s_mag: Mapping[int, NDArray], f_hz: NDArray,
                                 pairs: Mapping[int, int], band_hz: tuple[float, float],
                                 label: str) -> ResultRow:
    """Claim (Sec. V-A): "implementing the shaping filter mitigates this degradation".

    ``pairs`` maps a shaped case to its unshaped twin. Holds when each shaped case's largest
    excess over Case 1 in ``band_hz`` [dB] is strictly below its twin's (the excess reduced,
    by any amount).

    Parameters
    ----------
    s_mag : mapping of int to ndarray
        Case -> ``|S_er|`` (a magnitude, not dB) on ``f_hz``, Case 1 included.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    pairs : mapping of int to int
        Shaped case -> its unshaped twin (same CgLp and ``C_t``, no ``C_s``): 6 -> 4, 7 -> 5.
    band_hz : (float, float)
        The band, inclusive [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for k, twin, ex_k, ex_t in _twin_excess(s_mag, f_hz, pairs, band_hz):
        ok &= bool(ex_k < ex_t)
        parts.append(f"case {k}: max {ex_k:+.2f} dB over case 1 (case {twin}: {ex_t:+.2f} dB)")
    return claim(f"shaping_mitigates_sensitivity_excess_{label}", ok,
                 "; ".join(parts) + " (required: below the twin's)")


def sensitivity_lower_most_band(s_mag: Mapping[int, NDArray], f_hz: NDArray, cases: tuple,
                                band_hz: tuple[float, float], label: str) -> ResultRow:
    """Claim (Sec. IV-B, V-A): the reset cases have lower |S_er| than Case 1 over most of the band.

    "Most" is more than half of the band, measured on a logarithmic frequency axis.

    Parameters
    ----------
    s_mag : mapping of int to ndarray
        Case -> ``|S_er|`` (a magnitude, not dB) on ``f_hz``, Case 1 included.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    cases : tuple of int
        The reset cases compared with Case 1.
    band_hz : (float, float)
        The band, inclusive [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    band = _band(f_hz, band_hz)
    parts, ok = [], True
    for k in cases:
        frac = log_share(s_mag[k][band] < s_mag[1][band], f_hz[band])
        ok &= frac > 0.5
        parts.append(f"case {k}: {100 * frac:.0f} %")
    return claim(f"sensitivity_below_case1_most_of_{band_hz[0]:g}_{band_hz[1]:g}hz_{label}", ok,
                 "share of the band below case 1: " + "; ".join(parts))


def sensitivity_peak_below(s_mag: Mapping[int, NDArray], label: str, peak_db: float = 6.0
                           ) -> ResultRow:
    """Claim (Sec. IV-B): every case satisfies the 6 dB sensitivity-peak constraint.

    Parameters
    ----------
    s_mag : mapping of int to ndarray
        Case -> ``|S_er|`` (a magnitude, not dB) on any grid.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    peak_db : float
        The largest peak allowed [dB], inclusive.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    peaks = {k: float(mag_to_db(np.max(v))) for k, v in s_mag.items()}
    return claim(f"sensitivity_peak_below_{peak_db:g}db_{label}",
                 all(p <= peak_db for p in peaks.values()),
                 "; ".join(f"case {k}: {p:.2f} dB" for k, p in sorted(peaks.items())))


def harmonics_comparable(harmonics: Mapping[int, NDArray], f_hz: NDArray, cases: tuple,
                         band_hz: tuple[float, float], label: str, min_ratio: float = 0.5
                         ) -> ResultRow:
    """Claim (Sec. IV-B): in 80-160 Hz the error's harmonics are comparable to its fundamental.

    The paper: the "higher-order harmonic content ... becomes comparable to the fundamental
    response".

    ``harmonics`` maps case -> the error harmonics ``S_n`` (rows n = 1, 3, 5, ...; columns
    the Hz grid ``f_hz``), e.g. ``resetlab.loop.PseudoSensitivity.S``. The harmonic
    content is ``sqrt(sum_{n>1} |S_n|^2)``; "comparable" is read as at least ``min_ratio``
    (0.5: within a factor of two, 6 dB) of ``|S_1|``. Holds when, for every case of
    ``cases``, the largest ratio over ``band_hz`` reaches ``min_ratio``.

    Parameters
    ----------
    harmonics : mapping of int to ndarray
        Case -> ``S_n``, shape ``(harmonics, len(f_hz))``, the first row ``n = 1``.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    cases : tuple of int
        The cases that must show it.
    band_hz : (float, float)
        The band, inclusive [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    min_ratio : float
        The least ratio of the harmonic content to ``|S_1|`` [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    band = _band(f_hz, band_hz)
    parts, ok = [], True
    for k in cases:
        s = np.asarray(harmonics[k])[:, band]
        ratio = np.sqrt(np.sum(np.abs(s[1:]) ** 2, axis=0)) / np.abs(s[0])
        ok &= bool(ratio.max() >= min_ratio)
        parts.append(f"case {k}: harmonics up to {ratio.max():.2f} of |S_1| (at "
                     f"{f_hz[band][np.argmax(ratio)]:.0f} Hz; {mag_to_db(ratio.max()):+.1f} dB)")
    return claim(f"harmonics_comparable_to_fundamental_{band_hz[0]:g}_{band_hz[1]:g}hz_{label}",
                 ok, "; ".join(parts) + f" (required: at least {min_ratio:g})")


# -- plant claims (Sec. II, IV-A) ------------------------------------------------------------

def plant_collocated(plant) -> ResultRow:
    """Claim (Sec. II): pole-zero interlacing confirms the system is collocated.

    Parameters
    ----------
    plant : resetlab.plant.ModalPlant
        The plant (its ``modes``, ``zeros()`` and ``interlaced()``).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    poles = rad_to_hz(np.array([m.omega for m in plant.modes]))
    zeros = rad_to_hz(np.sort(np.unique(np.round(np.abs(plant.zeros()), 6))))
    return claim("plant_collocated_interlacing", plant.interlaced(),
                 "modes " + ", ".join(f"{x:.1f}" for x in poles) + " Hz; anti-resonances "
                 + ", ".join(f"{x:.1f}" for x in zeros) + " Hz")


def plant_phase_lag_below_resonance(plant, omega_n: float, min_lag_deg: float = 20.0
                                    ) -> ResultRow:
    """Claim (Sec. II): significant phase delay even below the first resonance.

    Read as: at half the first resonance, ``G`` lags by more than ``min_lag_deg``
    (20 deg, several times the few degrees a lightly damped mode alone gives there).

    Parameters
    ----------
    plant : resetlab.plant.ModalPlant
        The plant, called as ``plant(s)``.
    omega_n : float
        The first resonance [rad/s].
    min_lag_deg : float
        The least lag at ``omega_n / 2`` [deg], exclusive.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    lag = -rad_to_deg(np.angle(plant(1j * np.array([omega_n / 2]))[0]))
    return claim("plant_phase_lag_below_first_resonance", bool(lag > min_lag_deg),
                 f"phase of G at {rad_to_hz(omega_n / 2):.0f} Hz: {-lag:.1f} deg "
                 f"(required lag > {min_lag_deg:g} deg)")


def plant_higher_modes_above(plant, omega_min: float) -> ResultRow:
    """Claim (Sec. II): higher modes occur at and above 2000 Hz (``omega_min``).

    Parameters
    ----------
    plant : resetlab.plant.ModalPlant
        The plant; its modes from the third on are the higher ones (none: the claim fails).
    omega_min : float
        The lowest frequency allowed for them [rad/s].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    higher = [m.omega for m in plant.modes[2:]]
    return claim("plant_higher_modes_at_or_above_2000hz",
                 bool(higher) and min(higher) >= omega_min,
                 "higher modes at " + ", ".join(f"{rad_to_hz(w):.1f}" for w in higher) + " Hz")


def _peak_db(mag: NDArray, f_hz: NDArray, band_hz: tuple[float, float]) -> tuple[float, float]:
    """(largest |.| in ``band_hz`` [dB], its frequency [Hz])."""
    band = _band(f_hz, band_hz)
    i = int(np.argmax(mag[band]))
    return float(mag_to_db(mag[band][i])), float(f_hz[band][i])


def nrc_suppresses_resonance(g_mag: NDArray, damped_mag: NDArray, f_hz: NDArray,
                             band_hz: tuple[float, float], min_reduction_db: float = 20.0
                             ) -> ResultRow:
    """Claim (Sec. IV-A): the NRC yields "strong suppression of the dominant resonance".

    ``g_mag`` and ``damped_mag`` are ``|G|`` and ``|G/(1 + G C_d)|`` on the Hz grid ``f_hz``.
    Holds when the largest ``|G/(1 + G C_d)|`` in ``band_hz`` (around the first resonance) is
    at least ``min_reduction_db`` (20 dB: "strong" as an order of magnitude in amplitude)
    below the largest ``|G|`` there.

    Parameters
    ----------
    g_mag : ndarray
        ``|G|`` on ``f_hz`` (a magnitude, not dB).
    damped_mag : ndarray
        ``|G/(1 + G C_d)|``, the NRC-damped plant, on ``f_hz``.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    band_hz : (float, float)
        The band around the first resonance, inclusive [Hz].
    min_reduction_db : float
        The least reduction of the peak [dB].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    g, fg = _peak_db(g_mag, f_hz, band_hz)
    d, fd = _peak_db(damped_mag, f_hz, band_hz)
    return claim("nrc_suppresses_first_resonance", g - d >= min_reduction_db,
                 f"{band_hz[0]:g}-{band_hz[1]:g} Hz: peak |G| {g:+.1f} dB at {fg:.0f} Hz, damped "
                 f"{d:+.1f} dB at {fd:.0f} Hz (reduction {g - d:.1f} dB, required "
                 f"{min_reduction_db:g} dB)")


def nrc_does_not_amplify_mode(g_mag: NDArray, damped_mag: NDArray, f_hz: NDArray,
                              band_hz: tuple[float, float],
                              higher_band_hz: tuple[float, float] | None = None) -> ResultRow:
    """Claim (Sec. IV-A): the NRC acts "without amplifying the second mode".

    As :func:`nrc_suppresses_resonance`: holds when the largest ``|G/(1 + G C_d)|`` in
    ``band_hz`` (around the second mode) is not above the largest ``|G|`` there. The change
    at the higher modes (``higher_band_hz``), of which the paper says nothing, enters the note.

    Parameters
    ----------
    g_mag : ndarray
        ``|G|`` on ``f_hz`` (a magnitude, not dB).
    damped_mag : ndarray
        ``|G/(1 + G C_d)|``, the NRC-damped plant, on ``f_hz``.
    f_hz : ndarray
        The increasing frequency grid [Hz].
    band_hz : (float, float)
        The band around the second mode, inclusive [Hz].
    higher_band_hz : (float, float), optional
        A band around the higher modes whose change enters the note only [Hz].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    g, fg = _peak_db(g_mag, f_hz, band_hz)
    d, fd = _peak_db(damped_mag, f_hz, band_hz)
    note = (f"{band_hz[0]:g}-{band_hz[1]:g} Hz: peak |G| {g:+.1f} dB at {fg:.0f} Hz, damped "
            f"{d:+.1f} dB at {fd:.0f} Hz (change {d - g:+.1f} dB, required <= 0)")
    if higher_band_hz is not None:
        gh, fh = _peak_db(g_mag, f_hz, higher_band_hz)
        dh, _ = _peak_db(damped_mag, f_hz, higher_band_hz)
        note += (f"; higher mode ({higher_band_hz[0]:g}-{higher_band_hz[1]:g} Hz): peak |G| "
                 f"{gh:+.1f} dB at {fh:.0f} Hz, damped {dh:+.1f} dB (change {dh - gh:+.1f} dB)")
    return claim("nrc_does_not_amplify_second_mode", d <= g, note)


def nyquist_multiple(sample_time: float, range_hz: float, factor: float) -> ResultRow:
    """Claim (Sec. II): the Nyquist frequency is "more than six times" the range of interest.

    Six is ``factor``, the 0-3000 Hz range ``range_hz``.

    Holds when ``1/(2 sample_time) > factor * range_hz``.

    Parameters
    ----------
    sample_time : float
        The sampling time [s].
    range_hz : float
        The upper end of the range of interest [Hz].
    factor : float
        The multiple the Nyquist frequency must exceed [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    nyq = 0.5 / sample_time
    return claim(f"nyquist_above_{factor:g}x_{range_hz:g}hz", nyq > factor * range_hz,
                 f"t_s = {1e6 * sample_time:g} us: Nyquist {nyq / 1e3:.3f} kHz = "
                 f"{nyq / range_hz:.2f} x {range_hz:g} Hz (required more than {factor:g} x, "
                 f"i.e. above {factor * range_hz / 1e3:g} kHz)")


def nyquist_about(sample_time: float, stated_hz: float, atol_hz: float) -> ResultRow:
    """Claim (Sec. II): "a Nyquist frequency of approximately 16.66 kHz" (``stated_hz``).

    Holds when ``|1/(2 sample_time) - stated_hz| <= atol_hz`` (one unit of the printed last
    digit, 10 Hz: the paper truncates 16.667 to 16.66).

    Parameters
    ----------
    sample_time : float
        The sampling time [s].
    stated_hz : float
        The Nyquist frequency the paper states [Hz].
    atol_hz : float
        The allowed difference [Hz].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    nyq = 0.5 / sample_time
    name = f"{stated_hz / 1e3:g}".replace(".", "_")
    return claim(f"nyquist_about_{name}khz", abs(nyq - stated_hz) <= atol_hz,
                 f"t_s = {1e6 * sample_time:g} us: f_s {1e-3 / sample_time:.3f} kHz, Nyquist "
                 f"{nyq / 1e3:.4f} kHz (paper: {stated_hz / 1e3:g} kHz; allowed "
                 f"{atol_hz:g} Hz)")


def share_within(cells, share: float, claim_id: str) -> ResultRow:
    """Claim: at least ``share`` of the cells (objects with ``.within``) are within tolerance.

    Parameters
    ----------
    cells : sequence
        The cells (e.g. :class:`resetlab.paper.calibration.CalibrationCell`).
    share : float
        The least share within tolerance [-], inclusive.
    claim_id : str
        The claim's id.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    n = sum(c.within for c in cells)
    return claim(claim_id, n >= share * len(cells),
                 f"{n} of {len(cells)} cells within tolerance (required {100 * share:.0f} %)")


# -- time-domain claims (Sec. IV-B, IV-C, V-B) -----------------------------------------------

#: Slack on the count "two resets per period" (a mean over whole periods, exact in steady state).
_COUNT_TOL = 1e-9


def _resets_note(simulated: Mapping[int, float], predicted: Mapping[int, float] | None,
                 cases: Sequence[int]) -> str:
    parts = []
    for k in cases:
        pred = "" if predicted is None else f" (pseudo-sensitivity predicts {predicted[k]:g})"
        parts.append(f"case {k}: {simulated[k]:.3g} resets/period simulated{pred}")
    return "; ".join(parts)


def resets_above_two(simulated: Mapping[int, float], cases: Sequence[int], f_hz: float,
                     label: str, predicted: Mapping[int, float] | None = None) -> ResultRow:
    """Claim (Sec. IV-B, Fig. 6 top): more than two resets per period at ``f_hz``.

    ``simulated`` maps case -> mean number of resets per period of the
    steady-state sinusoidal response (whole periods, simulated loop). Holds
    when every case of ``cases`` has more than two (beyond ``2 + 1e-9``).
    ``predicted`` (the pseudo-sensitivity's N_r) only enters the note.

    Parameters
    ----------
    simulated : mapping of int to float
        Case -> mean number of resets per period of the steady-state sinusoidal response
        (whole periods, simulated loop).
    cases : sequence of int
        The cases that must show it.
    f_hz : float
        The sine's frequency [Hz] (for the claim's id).
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    predicted : mapping of int to float, optional
        Case -> the pseudo-sensitivity's ``N_r``; it only enters the note.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    ok = all(simulated[k] > 2.0 + _COUNT_TOL for k in cases)
    return claim(f"resets_per_period_above_2_at_{f_hz:g}hz_{label}", ok,
                 _resets_note(simulated, predicted, cases))


def resets_exactly_two(simulated: Mapping[int, float], cases: Sequence[int], f_hz: float,
                       label: str, predicted: Mapping[int, float] | None = None) -> ResultRow:
    """Claim (Sec. IV-C, Fig. 6 bottom): two resets per period at ``f_hz``.

    Holds when every case of ``cases`` has a mean of two resets per
    steady-state period (within 1e-9: over whole periods the count is an
    integer multiple of the number of periods).

    Parameters
    ----------
    simulated : mapping of int to float
        Case -> mean number of resets per period of the steady-state sinusoidal response
        (whole periods, simulated loop).
    cases : sequence of int
        The cases that must show it.
    f_hz : float
        The sine's frequency [Hz] (for the claim's id).
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    predicted : mapping of int to float, optional
        Case -> the pseudo-sensitivity's ``N_r``; it only enters the note.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    ok = all(abs(simulated[k] - 2.0) <= _COUNT_TOL for k in cases)
    return claim(f"resets_per_period_equal_2_at_{f_hz:g}hz_{label}", ok,
                 _resets_note(simulated, predicted, cases))


def fundamental_not_degraded(error_1: Mapping[int, float], pairs: Mapping[int, int],
                             f_hz: float, label: str, max_db: float = 0.1,
                             predicted: Mapping[int, float] | None = None) -> ResultRow:
    """Claim (Sec. IV-C, Fig. 6 bottom): C_s keeps the fundamental error of its unshaped twin.

    The paper: the shaping filter restores two resets per cycle "without degrading the
    fundamental tracking response".

    ``error_1`` maps case -> the first harmonic of the error per unit reference,
    ``|E_1/R_1|``, of the steady-state response at ``f_hz`` (simulated loop); ``pairs`` maps
    a shaped case to its unshaped twin (6 -> 4, 7 -> 5). Holds when no shaped case's
    ``|E_1|`` exceeds its twin's by more than ``max_db`` (0.1 dB, the resolution at which the
    paper prints loop gains: a smaller rise is no degradation it could show). ``predicted``
    (the HOSIDF ``|S_er,1|``) only enters the note.

    Parameters
    ----------
    error_1 : mapping of int to float
        Case -> ``|E_1/R_1|`` at ``f_hz`` [-], the shaped cases and their twins included.
    pairs : mapping of int to int
        Shaped case -> its unshaped twin (same CgLp and ``C_t``, no ``C_s``): 6 -> 4, 7 -> 5.
    f_hz : float
        The sine's frequency [Hz] (for the claim's id).
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    max_db : float
        The largest rise of ``|E_1|`` over the twin's allowed [dB].
    predicted : mapping of int to float, optional
        Case -> the HOSIDF ``|S_er,1|`` at ``f_hz``; it only enters the note.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    parts, ok = [], True
    for k, twin in pairs.items():
        d = float(mag_to_db(error_1[k] / error_1[twin]))
        ok &= d <= max_db
        pred = ("" if predicted is None else
                f"; HOSIDF {float(mag_to_db(predicted[k] / predicted[twin])):+.3f} dB")
        parts.append(f"case {k}: |E_1/R_1| {error_1[k]:.4f} vs case {twin} {error_1[twin]:.4f} "
                     f"({d:+.3f} dB{pred})")
    return claim(f"shaping_keeps_fundamental_error_at_{f_hz:g}hz_{label}", ok,
                 "; ".join(parts) + f" (allowed +{max_db:g} dB)")


def _table(rms: Mapping[int, ArrayLike], f_hz: ArrayLike) -> tuple[dict, np.ndarray]:
    f = np.asarray(f_hz, dtype=float).reshape(-1)
    out = {}
    for k, v in rms.items():
        a = np.asarray(v, dtype=float).reshape(-1)
        if a.shape != f.shape:
            raise ValueError(f"rms[{k}] must hold one value per frequency ({f.size}); "
                             f"got {a.size}")
        out[k] = a
    return out, f


#: Printed resolution of Table VII [um]: values equal at it are a tie.
RMS_RESOLUTION = 1e-4


def _order(a: NDArray, b: NDArray, resolution: float) -> NDArray:
    """Sign of ``a - b`` after rounding both to ``resolution`` (-1 below, 0 tie, +1 above)."""
    return np.sign(np.round(a / resolution) - np.round(b / resolution)).astype(int)


def _at(f: NDArray, mask: NDArray) -> str:
    """``"1, 5 Hz"``, or ``"none"``."""
    return (", ".join(f"{x:g}" for x in f[mask]) + " Hz") if mask.any() else "none"


def rms_below_baseline(rms: Mapping[int, ArrayLike], f_hz: ArrayLike, label: str,
                       cases: Sequence[int] = (2, 3, 4, 5, 6, 7),
                       resolution: float = RMS_RESOLUTION) -> ResultRow:
    """Claim (Sec. V-B): the reset cases' RMS error is below Case 1's at every frequency.

    The paper: "a consistent reduction in RMS error for CgLp-assisted reset cases compared
    to the baseline linear controller".

    ``rms`` maps case -> RMS error [um] at the frequencies ``f_hz``. "Consistent" is read as
    at every frequency: each case of ``cases`` is below Case 1 at every frequency, ties at
    the printed resolution (``resolution``, 0.0001 um) aside, and above it at none.

    Parameters
    ----------
    rms : mapping of int to array_like
        Case -> RMS tracking error [um], one value per frequency of ``f_hz``.
    f_hz : array_like
        The triangle frequencies [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    cases : sequence of int
        The reset cases compared with Case 1.
    resolution : float
        The printed resolution of Table VII [um]: values equal once rounded to it tie.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.

    Raises
    ------
    ValueError
        If an entry of ``rms`` does not hold one value per frequency.
    """
    tab, f = _table(rms, f_hz)
    parts, ok = [], True
    for k in cases:
        o = _order(tab[k], tab[1], resolution)
        ok &= bool(np.all(o <= 0) and np.any(o < 0))
        parts.append(f"case {k}: below case 1 at {np.count_nonzero(o < 0)}/{f.size} (tie at "
                     f"{_at(f, o == 0)}; above at {_at(f, o > 0)})")
    return claim(f"rms_below_case1_{label}", ok,
                 "; ".join(parts) + " (required: above at none)")


def rms_lower_with_lead(rms: Mapping[int, ArrayLike], f_hz: ArrayLike, label: str,
                        cases: Sequence[int] = (2, 3, 4, 5),
                        resolution: float = RMS_RESOLUTION) -> ResultRow:
    """Claim (Sec. V-B): "improved performance as the designed phase lead increases".

    ``cases`` are ordered by increasing lead (Cases 2-5: 5, 10, 15, 20 deg). Read as a
    monotone order at every frequency: no case is above the case with the next smaller
    lead (ties at the printed ``resolution`` allowed), and the largest-lead case is below
    the smallest-lead one at every frequency (an improvement, not only no worsening).

    Parameters
    ----------
    rms : mapping of int to array_like
        Case -> RMS tracking error [um], one value per frequency of ``f_hz``.
    f_hz : array_like
        The triangle frequencies [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    cases : sequence of int
        The cases in order of increasing lead.
    resolution : float
        The printed resolution of Table VII [um]: values equal once rounded to it tie.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.

    Raises
    ------
    ValueError
        If an entry of ``rms`` does not hold one value per frequency.
    """
    tab, f = _table(rms, f_hz)
    first, last = cases[0], cases[-1]
    end = _order(tab[last], tab[first], resolution)
    ok = bool(np.all(end < 0))
    parts = [f"case {last} below case {first} at {np.count_nonzero(end < 0)}/{f.size}"]
    for a, b in zip(cases[:-1], cases[1:], strict=True):
        o = _order(tab[b], tab[a], resolution)
        ok &= bool(np.all(o <= 0))
        parts.append(f"case {b} above case {a} at {_at(f, o > 0)}")
    return claim(f"rms_lower_with_more_lead_{label}", ok, "; ".join(parts)
                 + " (required: the first at all, the others at none)")


def shaping_lowers_rms(rms: Mapping[int, ArrayLike], f_hz: ArrayLike, label: str,
                       pairs: Mapping[int, int] | None = None,
                       resolution: float = RMS_RESOLUTION) -> ResultRow:
    """Claim (Sec. V-B): the shaped cases' RMS error is below their unshaped twins' (6 < 4, 7 < 5).

    The paper: the shaping filter "yields an additional reduction in RMS error compared to
    the corresponding cases without shaping".

    ``pairs`` maps a shaped case to its unshaped twin (default ``{6: 4, 7: 5}``). Holds when
    each shaped case is above its twin at no frequency and below it at every frequency
    where the two do not tie at the printed ``resolution`` (at least at one).

    Parameters
    ----------
    rms : mapping of int to array_like
        Case -> RMS tracking error [um], one value per frequency of ``f_hz``.
    f_hz : array_like
        The triangle frequencies [Hz].
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    pairs : mapping of int to int, optional
        Shaped case -> its unshaped twin (default ``{6: 4, 7: 5}``).
    resolution : float
        The printed resolution of Table VII [um]: values equal once rounded to it tie.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.

    Raises
    ------
    ValueError
        If an entry of ``rms`` does not hold one value per frequency.
    """
    tab, f = _table(rms, f_hz)
    pairs = {6: 4, 7: 5} if pairs is None else dict(pairs)
    parts, ok = [], True
    for k, twin in pairs.items():
        o = _order(tab[k], tab[twin], resolution)
        ok &= bool(np.all(o <= 0) and np.any(o < 0))
        rel = 100.0 * (tab[k] / tab[twin] - 1.0)
        parts.append(f"case {k} below case {twin} at {np.count_nonzero(o < 0)}/{f.size}, above "
                     f"at {_at(f, o > 0)} (change {rel.min():+.1f} to {rel.max():+.1f} %)")
    return claim(f"shaping_lowers_rms_{label}", ok, "; ".join(parts) +
                 " (required: above at none)")


def tracking_difference_negligible(errors: Mapping[float, Mapping[int, ArrayLike]], label: str,
                                   pairs: Mapping[int, int] | None = None,
                                   max_rel: float = 0.1) -> ResultRow:
    """Claim (Sec. V-B): the shaped cases' tracking errors differ negligibly from their twins'.

    The paper omits the shaping-filter cases "as their time-domain differences are visually
    negligible".

    ``errors`` maps a reference frequency [Hz] -> case -> the steady-state tracking error
    samples (the same window for every case); ``pairs`` maps a shaped case to its twin
    (default ``{6: 4, 7: 5}``). The difference is the RMS of ``e_k - e_twin`` relative to the
    RMS of ``e_twin``; "negligible" is read as an order of magnitude below the signal: at
    most ``max_rel`` (10 %) at every frequency and for every pair.

    Parameters
    ----------
    errors : mapping
        Reference frequency [Hz] -> {case: error samples [um]}, one window for every case.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).
    pairs : mapping of int to int, optional
        Shaped case -> its unshaped twin (default ``{6: 4, 7: 5}``).
    max_rel : float
        The largest relative RMS difference allowed [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    pairs = {6: 4, 7: 5} if pairs is None else dict(pairs)
    parts, ok = [], True
    for f in sorted(errors):
        for k, twin in pairs.items():
            a, b = (np.asarray(errors[f][c], dtype=float) for c in (k, twin))
            rel = float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b ** 2)))
            ok &= rel <= max_rel
            parts.append(f"{f:g} Hz case {k} vs {twin}: {100 * rel:.1f} %")
    return claim(f"shaped_error_difference_below_{100 * max_rel:g}pct_{label}", ok,
                 "; ".join(parts) + f" of the error RMS (allowed {100 * max_rel:g} %)")


def crossover_order(omega_b: Mapping[int, float], higher: int, lower: int, label: str
                    ) -> ResultRow:
    """Claim (Table VI): Case ``higher`` has a higher open-loop crossover than Case ``lower``.

    ``omega_b`` maps case -> crossover [rad/s]. Holds when
    ``omega_b[higher] > omega_b[lower]`` (the paper: 325.1 Hz for Case 5 vs
    310.5 Hz for Case 4, with the same linear controller).

    Parameters
    ----------
    omega_b : mapping of int to float
        Case -> crossover [rad/s].
    higher : int
        The case that must cross over higher.
    lower : int
        The case that must cross over lower.
    label : str
        Suffix of the claim's id: the data it is checked on (``table_vi``, ``tuned``, ...).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    hi, lo = rad_to_hz(omega_b[higher]), rad_to_hz(omega_b[lower])
    return claim(f"omega_b_case{higher}_above_case{lower}_{label}", bool(hi > lo),
                 f"case {higher}: {hi:.1f} Hz, case {lower}: {lo:.1f} Hz "
                 f"(difference {hi - lo:+.1f} Hz)")


# -- claims with their parameters fixed here (stability, calibration, design, shaping) -------

def base_linear_loops_stable(loops: Mapping[int, object]) -> ResultRow:
    """Claim (Sec. III, V): every case runs in closed loop, so its base-linear loop is stable.

    ``loops`` maps case -> :class:`resetlab.loop.DualLoop` (built with
    ``check_stability=False``, so an unstable case gives a verdict instead of
    an exception). Holds when the largest real part of every case's
    base-linear closed-loop poles is negative (threshold 0 rad/s, strict).

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> its loop.

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    largest = {k: float(loops[k].closed_loop_poles().real.max()) for k in sorted(loops)}
    return claim("base_linear_loops_stable", max(largest.values()) < 0,
                 "largest real part of the closed-loop poles: "
                 + ", ".join(f"case {k}: {v:.1f}" for k, v in largest.items()) + " rad/s")


def recalibration_reproduces_stored_cells(cells, stored_cells: Mapping[tuple, float],
                                          max_change: float = 0.1) -> ResultRow:
    """Claim (this project): a recalibration reproduces the stored plant's Table VI cells.

    ``cells`` are the recalibrated :class:`resetlab.paper.calibration.CalibrationCell`
    (``quantity``, ``case``, ``model``, ``tolerance``); ``stored_cells`` maps
    (quantity, case) -> the stored plant's value
    (:func:`resetlab.paper.calibration.model_cells`). Holds when no cell moves
    by more than ``max_change`` (0.1) of its tolerance.

    Parameters
    ----------
    cells : sequence of CalibrationCell
        The recalibrated cells.
    stored_cells : mapping
        (quantity, case) -> the stored plant's value, every cell of ``cells`` included.
    max_change : float
        The largest change allowed, in units of a cell's tolerance [-].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    worst = max(abs(c.model - stored_cells[c.quantity, c.case]) / c.tolerance for c in cells)
    return claim("recalibration_reproduces_stored_cells", worst <= max_change,
                 f"largest change of a cell: {worst:.3f} of its tolerance (allowed {max_change:g})")


def table_vi_mostly_within(cells) -> ResultRow:
    """Claim (this project): at least 80 % of the Table VI cells are within tolerance.

    :func:`share_within` with share 0.8 over ``cells`` (objects with ``.within``,
    e.g. the calibration's 28 cells; 4 are known deviations, so 24 of 28 pass).

    Parameters
    ----------
    cells : sequence
        The cells (objects with ``.within``).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    return share_within(cells, 0.8, "table_vi_at_least_80pct_within_tolerance")


def design_crossover_near_table_iii(crossovers: Mapping[int, float],
                                    table_iii: Mapping[int, float]) -> ResultRow:
    """Claim (Sec. IV-A): each CgLp's design crossover is within 3 % of Table III's omega_b.

    :func:`design_crossover_near` with ``rtol`` 0.03 (the model tolerance of a
    crossover in ``expected/``); both maps are case -> frequency [rad/s].

    Parameters
    ----------
    crossovers : mapping of int to float
        Case -> the CgLp's design crossover [rad/s].
    table_iii : mapping of int to float
        Case -> Table III's omega_b [rad/s].

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    return design_crossover_near(crossovers, table_iii, 0.03, "table_iii_omega_b")


def shaping_keeps_crossover_phase(cg: CgLp, shaping: ct.LTI, omega_c: float, case: int
                                  ) -> ResultRow:
    """Claim (Sec. IV-C): C_s preserves the phase lead at the design crossover ``omega_c``.

    :func:`shaping_preserves_crossover_phase` with a tolerance of 2 deg on the
    first-harmonic phase of the CgLp with and without C_s.

    Parameters
    ----------
    cg : CgLp
        The case's CgLp.
    shaping : control.LTI
        Its shaping filter ``C_s``.
    omega_c : float
        The design crossover [rad/s].
    case : int
        The case number (the row's case).

    Returns
    -------
    ResultRow
        The claim's row (:func:`~resetlab.paper.results.claim`): value 1 if it holds; its note
        gives the numbers behind the verdict.
    """
    return shaping_preserves_crossover_phase(cg, shaping, omega_c, case, np.deg2rad(2.0))
