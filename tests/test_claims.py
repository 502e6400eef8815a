"""The claims' verdicts are computed: every claim of resetlab.paper.claims returns 1 on inputs
just inside its stated threshold and 0 just outside (thresholds from each docstring)."""

from types import SimpleNamespace

import numpy as np
import pytest

import resetlab as rl
from resetlab.margins import LoopMargins
from resetlab.paper import claims, paper_case
from resetlab.units import db_to_mag, deg_to_rad, hz_to_rad

OMEGA = np.geomspace(1.0, 100.0, 201)  # holds 10.0 exactly (index 100)


class _Element:
    """A stand-in CgLp: ``hosidf(omega, n, shaping)`` from given functions of omega, one per
    (harmonic, shaped or not), so a claim's inputs can be put on either side of its threshold."""

    def __init__(self, h1=None, h3=None, h1_shaped=None, h3_shaped=None):
        self._h = {(1, False): h1, (3, False): h3, (1, True): h1_shaped, (3, True): h3_shaped}

    def hosidf(self, omega, n=1, shaping=None):
        w = np.asarray(omega, dtype=float)
        return np.asarray(self._h[n, shaping is not None](w), dtype=complex) * np.ones(w.shape)

    phase_lead_peak = rl.CgLp.phase_lead_peak  # the library's, on this element's hosidf


def _hump(w, centre, width=0.15):
    """1 at ``centre``, falling off over ``width`` decades (0 a decade away, to rounding)."""
    return np.exp(-(np.log10(w / centre) / width) ** 2)


#: On OMEGA (10**(i/100) rad/s) these lie on the grid: the dip, the peak lead, the rise.
DIP_AT, LEAD_AT, RISE_AT = 10.0 ** 0.3, 10.0, 10.0 ** 1.7


def _dip_rise(dip_db, rise_db, dip_at=DIP_AT, rise_at=RISE_AT, lead_at=LEAD_AT):
    """H_1 whose gain dips by ``dip_db`` at ``dip_at`` and rises by ``rise_db`` at ``rise_at``
    [dB], with a phase-lead bump peaking at ``lead_at``."""
    return _Element(h1=lambda w: db_to_mag(dip_db * _hump(w, dip_at) + rise_db * _hump(w, rise_at))
                    * np.exp(0.3j * _hump(w, lead_at, 0.5)))


def _lead_and_third(third_at):
    """H_1 with a lead bump at 10 (half its peak within 10**+-0.42) and |H_3| peaking at
    ``third_at``."""
    return _Element(h1=lambda w: np.exp(0.3j * _hump(w, 10.0, 0.5)),
                    h3=lambda w: _hump(w, third_at, 0.5))


def _h3(level):
    """|H_3| equal to ``level`` (a number or a function of omega)."""
    return _Element(h3=lambda w: level(w) if callable(level) else level * np.ones(w.shape))


def _changed(gain_db, phase_deg):
    """H_1 of 1 without C_s and changed by ``gain_db`` and ``phase_deg`` with it."""
    return _Element(h1=lambda w: np.ones(w.shape),
                    h1_shaped=lambda w: db_to_mag(gain_db) * np.exp(1j * deg_to_rad(phase_deg))
                    * np.ones(w.shape))


def _phase(below_deg, above_deg, corner):
    """H_1 of unit gain with phase below_deg under ``corner`` and above_deg from it on."""
    return _Element(h1=lambda w: np.exp(1j * deg_to_rad(np.where(w < corner, below_deg,
                                                                     above_deg))))


def _bump(peak_at):
    """H_1 with a phase-lead bump peaking at ``peak_at``."""
    return _Element(h1=lambda w: np.exp(0.3j * np.exp(-np.log(w / peak_at) ** 2)))


def _third(reduction_db):
    """|H_3| 1 without and reduction_db (an array over the grid, or a number) lower with C_s."""
    return _Element(h3=lambda w: np.ones(w.shape),
                    h3_shaped=lambda w: db_to_mag(-np.broadcast_to(reduction_db, w.shape)))


def _shifted(shift_deg):
    """H_1 phase 10 deg without C_s and 10 + shift_deg with."""
    return _Element(h1=lambda w: np.exp(1j * deg_to_rad(10.0)),
                    h1_shaped=lambda w: np.exp(1j * deg_to_rad(10.0 + shift_deg)))


CS = rl.lead_lag(2.0, 5.0)  # a shaping filter; the stand-ins only look at whether there is one
_DR = {5: (-0.3, 0.5), 10: (-0.6, 1.0), 20: (-1.49, 1.51)}  # growing; the largest near -1, +2


def _designs(**over):
    """Three dip-and-rise designs (5, 10, 20 deg), ``over`` replacing one (``d20=(dip, rise)``)."""
    pairs = {**_DR, **{int(k[1:]): v for k, v in over.items()}}
    return {phi: _dip_rise(*v) for phi, v in pairs.items()}


def _m(pm_deg, gm_db):
    return LoopMargins(1.0, deg_to_rad(pm_deg), db_to_mag(gm_db), 2.0)


def _plant(f3_hz=2582.0, n_modes=3):
    modes = [rl.Mode(hz_to_rad(f), 0.02, r) for f, r in zip((710.0, 1150.0, f3_hz),
                                                            (0.8, 0.15, 0.05), strict=True)]
    return rl.ModalPlant(0.4, 150e-6, hz_to_rad(3000.0), tuple(modes[:n_modes]))


def _delay(lag_deg, omega_n):
    """G = e^{-s tau} lagging by lag_deg at omega_n/2."""
    tau = deg_to_rad(lag_deg) / (omega_n / 2)
    return lambda s: np.exp(-np.asarray(s) * tau)


def _cells(n_within, n):
    return [SimpleNamespace(within=i < n_within) for i in range(n)]


def _poles(largest_real):
    return SimpleNamespace(closed_loop_poles=lambda: np.array([-50.0 + 3j, largest_real + 9j]))


def _recalibrated(change):
    """One recalibrated cell moved by ``change`` of its tolerance from the stored value."""
    cells = [SimpleNamespace(quantity="pm", case=1, model=60.0 + 2.0 * change, tolerance=2.0),
             SimpleNamespace(quantity="gm", case=1, model=6.3, tolerance=0.5)]
    return cells, {("pm", 1): 60.0, ("gm", 1): 6.3}


F3 = np.array([10.0, 50.0, 100.0])  # three frequencies [Hz] for the RMS claims


def _rms(**over):
    """RMS tables of cases 1-7 at F3: Case 1 the highest, 2-5 falling with lead, 6 < 4, 7 < 5;
    ``over`` replaces a case's row."""
    base = {1: [10.0, 10.0, 10.0], 2: [9.0, 9.0, 9.0], 3: [8.0, 8.0, 8.0], 4: [7.0, 7.0, 7.0],
            5: [6.0, 6.0, 6.0], 6: [6.5, 6.5, 6.5], 7: [5.5, 5.5, 5.5]}
    return {k: np.array(over.get(f"c{k}", v), dtype=float) for k, v in base.items()}


F_HZ = np.linspace(1.0, 200.0, 200)
BAND = (81.0, 90.0)  # 10 grid points


def _s(**cases_db):
    """|S| of Case 1 (0 dB) and of other cases: dB offsets over BAND (a number or 10 values)."""
    out = {1: np.ones(F_HZ.size)}
    inside = (F_HZ >= BAND[0]) & (F_HZ <= BAND[1])
    for name, db in cases_db.items():
        v = np.ones(F_HZ.size)
        v[inside] = db_to_mag(np.broadcast_to(db, (int(inside.sum()),)))
        out[int(name[1:])] = v
    return out


def _harmonics(ratio):
    """Error harmonics of Case 4: |S_1| = 1 and |S_3| = 0.1, ``ratio`` at one point of BAND."""
    s3 = np.full(F_HZ.size, 0.1)
    s3[np.flatnonzero((F_HZ >= BAND[0]) & (F_HZ <= BAND[1]))[4]] = ratio
    return {4: np.vstack([np.ones(F_HZ.size), s3, np.zeros(F_HZ.size)])}


def _above(n_low):
    """Case 4 0.01 dB above Case 1 at the lowest ``n_low`` of BAND's 10 points, below at the rest.
    On a log axis 4 points are 40 % of the band, 6 points 62 %."""
    return _s(c4=np.r_[[0.01] * n_low, [-0.01] * (10 - n_low)])


def _modes(damped_peak):
    """|G| with a 20 dB peak at 100 Hz and |G/(1 + G C_d)| peaking at ``damped_peak``."""
    g = np.ones(F_HZ.size)
    g[99] = 10.0
    d = np.full(F_HZ.size, 0.01)
    d[99] = damped_peak
    return g, d


def _traces(rel):
    """Tracking errors at 50 Hz: the shaped ones differ from their twins by ``rel`` in RMS."""
    t = np.linspace(0.0, 1.0, 1000, endpoint=False)
    e = np.sign(np.sin(2 * np.pi * 5 * t))  # RMS 1
    d = np.cos(2 * np.pi * 7 * t) * np.sqrt(2.0)  # RMS 1, the difference's shape
    return {50.0: {4: e, 5: e, 6: e + rel * d, 7: e}}


_UP = {k: hz_to_rad(260.0 + 10 * k) for k in range(1, 6)}
_C1 = {k: hz_to_rad(800.0 + (k > 1)) for k in range(1, 8)}  # Cases 2-7 1 Hz above Case 1
_TOL55 = 0.5 + 0.018 * np.hypot(270.4, 325.1)  # increase_about's allowance for 55 Hz
_LAG = rl.lead_lag(5.0, 2.0)  # (1 + s/5)/(1 + s/2): a lag, phase < 0 at every omega > 0

# (claim, what, call, verdict): each call sits just inside (1) or outside (0) the threshold
TABLE = [
    ("cglp_gain_variation", "dip then rise, growing; the largest -1.49 and +1.51 dB",
     lambda: claims.cglp_gain_variation(_designs(), OMEGA), 1),
    ("cglp_gain_variation", "the largest rise 1.49 dB: not about 2 dB",
     lambda: claims.cglp_gain_variation(_designs(d20=(-1.0, 1.49)), OMEGA), 0),
    ("cglp_gain_variation", "the largest dip -0.49 dB: not about -1 dB",
     lambda: claims.cglp_gain_variation(_designs(d10=(-0.4, 1.0), d20=(-0.49, 2.0)), OMEGA), 0),
    ("cglp_gain_variation", "a flat 0 dB",
     lambda: claims.cglp_gain_variation({20: _dip_rise(0.0, 0.0)}, OMEGA), 0),
    ("cglp_gain_variation", "a dip of 0.09 dB only",
     lambda: claims.cglp_gain_variation(_designs(d5=(-0.09, 0.5)), OMEGA), 0),
    ("cglp_gain_variation", "the rise before the dip",
     lambda: claims.cglp_gain_variation(
         {**_designs(), 5: _dip_rise(-0.3, 0.5, dip_at=RISE_AT, rise_at=DIP_AT)}, OMEGA), 0),
    ("cglp_gain_variation", "the dip more than a decade below the peak lead",
     lambda: claims.cglp_gain_variation(
         {**_designs(), 5: _dip_rise(-0.3, 0.5, lead_at=RISE_AT)}, OMEGA), 0),
    ("cglp_gain_variation", "the dip shrinks with lead (the spread grows)",
     lambda: claims.cglp_gain_variation(_designs(d10=(-0.7, 1.2), d20=(-0.69, 2.0)), OMEGA), 0),
    ("cglp_gain_variation", "the spread shrinks with lead",
     lambda: claims.cglp_gain_variation({5: _dip_rise(-1.2, 2.0), 10: _dip_rise(-1.0, 1.8)},
                                        OMEGA), 0),
    ("cglp_low_frequency_lag", "2.99 deg below the crossover (10 above does not count)",
     lambda: claims.cglp_low_frequency_lag({5: _phase(-2.99, -10.0, 10.0)}, {5: 10.0}, OMEGA),
     1),
    ("cglp_low_frequency_lag", "3.01 deg",
     lambda: claims.cglp_low_frequency_lag({5: _phase(-3.01, 0.0, 10.0)}, {5: 10.0}, OMEGA), 0),
    ("cglp_peak_above_crossover", "peak 10 > crossover 9.9",
     lambda: claims.cglp_peak_above_crossover({5: _bump(10.0)}, {5: 9.9}, OMEGA), 1),
    ("cglp_peak_above_crossover", "peak 10 < crossover 10.1",
     lambda: claims.cglp_peak_above_crossover({5: _bump(10.0)}, {5: 10.1}, OMEGA), 0),
    ("cglp_peak_lead_exceeds", "peak 0.3 rad = 17.19 deg > 17.1",
     lambda: claims.cglp_peak_lead_exceeds({17.1: _bump(10.0)}, OMEGA), 1),
    ("cglp_peak_lead_exceeds", "17.19 deg < 17.2",
     lambda: claims.cglp_peak_lead_exceeds({5.0: _bump(10.0), 17.2: _bump(10.0)}, OMEGA), 0),
    ("cglp_third_harmonic_peak_in_lead_region", "|H_3| peak at 5, lead above half 3.8..26",
     lambda: claims.cglp_third_harmonic_peak_in_lead_region({5: _lead_and_third(5.0)}, OMEGA), 1),
    ("cglp_third_harmonic_peak_in_lead_region", "|H_3| peak at 3.5, outside",
     lambda: claims.cglp_third_harmonic_peak_in_lead_region({5: _lead_and_third(3.5)}, OMEGA), 0),
    ("third_harmonic_grows_with_lead", "1 % more at every frequency",
     lambda: claims.third_harmonic_grows_with_lead({5: _h3(1.0), 10: _h3(1.01)}, OMEGA), 1),
    ("third_harmonic_grows_with_lead", "equal above 50 rad/s",
     lambda: claims.third_harmonic_grows_with_lead(
         {5: _h3(1.0), 10: _h3(lambda w: np.where(w < 50.0, 2.0, 1.0))}, OMEGA), 0),
    ("design_crossover_near", "+2.9 % and -2.9 % within 3 %",
     lambda: claims.design_crossover_near({2: 102.9, 3: 97.1}, {2: 100.0, 3: 100.0}, 0.03, "x"),
     1),
    ("design_crossover_near", "-3.1 %",
     lambda: claims.design_crossover_near({2: 102.9, 3: 96.9}, {2: 100.0, 3: 100.0}, 0.03, "x"),
     0),
    ("design_crossover_near_table_iii", "+2.99 %",
     lambda: claims.design_crossover_near_table_iii({4: 102.99}, {4: 100.0}), 1),
    ("design_crossover_near_table_iii", "+3.01 %",
     lambda: claims.design_crossover_near_table_iii({4: 103.01}, {4: 100.0}), 0),
    ("shaping_reduces_third_harmonic", "3.01 dB everywhere",
     lambda: claims.shaping_reduces_third_harmonic(_third(3.01), CS, OMEGA, 6), 1),
    ("shaping_reduces_third_harmonic", "2.99 dB mean",
     lambda: claims.shaping_reduces_third_harmonic(_third(2.99), CS, OMEGA, 6), 0),
    ("shaping_reduces_third_harmonic", "mean 5 dB but an increase at one frequency",
     lambda: claims.shaping_reduces_third_harmonic(
         _third(np.where(np.arange(OMEGA.size) == 7, -0.01, 5.0)), CS, OMEGA, 6), 0),
    ("shaping_preserves_crossover_phase", "0.99 deg within 1 deg",
     lambda: claims.shaping_preserves_crossover_phase(_shifted(-0.99), CS, 10.0, 6,
                                                      deg_to_rad(1.0)), 1),
    ("shaping_preserves_crossover_phase", "1.01 deg",
     lambda: claims.shaping_preserves_crossover_phase(_shifted(1.01), CS, 10.0, 6,
                                                      deg_to_rad(1.0)), 0),
    ("shaping_keeps_crossover_phase", "1.99 deg within 2 deg",
     lambda: claims.shaping_keeps_crossover_phase(_shifted(1.99), CS, 10.0, 7), 1),
    ("shaping_keeps_crossover_phase", "-2.01 deg",
     lambda: claims.shaping_keeps_crossover_phase(_shifted(-2.01), CS, 10.0, 7), 0),
    ("shaping_lags_below", "a lag filter",
     lambda: claims.shaping_lags_below(_LAG, OMEGA, 6), 1),
    ("shaping_lags_below", "a gain: phase 0, not < 0",
     lambda: claims.shaping_lags_below(rl.lead_lag(2.0, 2.0), OMEGA, 6), 0),
    ("shaping_lags_below", "a lead filter",
     lambda: claims.shaping_lags_below(CS, OMEGA, 6), 0),
    ("shaping_keeps_high_frequencies", "0.099 dB and 1.99 deg",
     lambda: claims.shaping_keeps_high_frequencies(_changed(0.099, -1.99), CS, OMEGA, 6), 1),
    ("shaping_keeps_high_frequencies", "0.101 dB",
     lambda: claims.shaping_keeps_high_frequencies(_changed(-0.101, 0.0), CS, OMEGA, 6), 0),
    ("shaping_keeps_high_frequencies", "2.01 deg",
     lambda: claims.shaping_keeps_high_frequencies(_changed(0.0, 2.01), CS, OMEGA, 7), 0),
    ("crossover_grows_with_lead", "strictly increasing over 1-5",
     lambda: claims.crossover_grows_with_lead(_UP, "x"), 1),
    ("crossover_grows_with_lead", "Case 5 equal to Case 4",
     lambda: claims.crossover_grows_with_lead({**_UP, 5: _UP[4]}, "x"), 0),
    ("crossover_grows_with_lead", "Case 3 missing",
     lambda: claims.crossover_grows_with_lead({k: v for k, v in _UP.items() if k != 3}, "x"), 0),
    ("increase_about", "55 Hz + 0.5 Hz rounding + 1.8 % of 270.4 and 325.1 Hz in quadrature, less"
     " 0.01 Hz", lambda: claims.increase_about(
         {1: hz_to_rad(270.0), 5: hz_to_rad(270.0 + 55.0 + _TOL55 - 0.01)}, "w", 55.0, 5, "x",
         (270.4, 325.1)), 1),
    ("increase_about", "55 Hz - the allowance + 0.01 Hz",
     lambda: claims.increase_about({1: hz_to_rad(270.0), 5: hz_to_rad(270.0 + 55.0 - _TOL55
                                                                        + 0.01)},
                                   "w", 55.0, 5, "x", (270.4, 325.1)), 1),
    ("increase_about", "0.01 Hz beyond the allowance",
     lambda: claims.increase_about({1: hz_to_rad(270.0), 5: hz_to_rad(270.0 + 55.0 + _TOL55
                                                                        + 0.01)},
                                   "w", 55.0, 5, "x", (270.4, 325.1)), 0),
    ("increase_about", "0.01 Hz below the allowance (+43.9 Hz, the virtual experiment's, fails)",
     lambda: claims.increase_about({1: hz_to_rad(270.0), 5: hz_to_rad(270.0 + 55.0 - _TOL55
                                                                        - 0.01)},
                                   "w", 55.0, 5, "x", (270.4, 325.1)), 0),
    ("increase_about", "2.5 Hz of rounding: +65 - 2.5 - 7.61 + 0.01 Hz",
     lambda: claims.increase_about(
         {1: hz_to_rad(265.5), 5: hz_to_rad(265.5 + 65.0 - 2.5 - 0.018 * np.hypot(265.5, 329.3)
                                            + 0.01)}, "w", 65.0, 5, "x", (265.5, 329.3), 2.5), 1),
    ("increase_about", "2.5 Hz of rounding, 0.01 Hz beyond",
     lambda: claims.increase_about(
         {1: hz_to_rad(265.5), 5: hz_to_rad(265.5 + 65.0 + 2.5 + 0.018 * np.hypot(265.5, 329.3)
                                            + 0.01)}, "w", 65.0, 5, "x", (265.5, 329.3), 2.5), 0),
    ("above_case1", "Cases 2-7 1 Hz above Case 1",
     lambda: claims.above_case1(_C1, "w", "x"), 1),
    ("above_case1", "Case 2 equal to Case 1",
     lambda: claims.above_case1({**_C1, 2: _C1[1]}, "w", "x"), 0),
    ("above_case1", "Case 7 below Case 1 (the paper's Case 2 omega_c: 805.4 < 809.1 Hz)",
     lambda: claims.above_case1({**_C1, 7: hz_to_rad(799.0)}, "w", "x"), 0),
    ("above_frequency", "710.1 Hz > 710 Hz",
     lambda: claims.above_frequency({1: hz_to_rad(800.0), 2: hz_to_rad(710.1)}, "w", 710.0, "x"),
     1),
    ("above_frequency", "709.9 Hz",
     lambda: claims.above_frequency({1: hz_to_rad(800.0), 2: hz_to_rad(709.9)}, "w", 710.0, "x"),
     0),
    ("margins_held", "PM 59.96 and GM 5.96 print as 60.0 and 6.0",
     lambda: claims.margins_held({1: _m(59.96, 5.96), 2: _m(70.0, 9.0)}, "x"), 1),
    ("margins_held", "PM 59.94 prints as 59.9",
     lambda: claims.margins_held({1: _m(59.94, 7.0)}, "x"), 0),
    ("margins_held", "GM 5.94 prints as 5.9",
     lambda: claims.margins_held({1: _m(65.0, 5.94)}, "x"), 0),
    ("pm_below_without_cglp", "PM 59.94 prints as 59.9 < 60",
     lambda: claims.pm_below_without_cglp({2: _m(40.0, 6.0), 3: _m(59.94, 6.0)}, "x"), 1),
    ("pm_below_without_cglp", "PM 59.96 prints as 60.0",
     lambda: claims.pm_below_without_cglp({2: _m(40.0, 6.0), 3: _m(59.96, 6.0)}, "x"), 0),
    ("pm_shortfall_slight", "10.0 deg short",
     lambda: claims.pm_shortfall_slight({2: _m(55.0, 6.0), 5: _m(50.0, 6.0)}, "x"), 1),
    ("pm_shortfall_slight", "10.1 deg short",
     lambda: claims.pm_shortfall_slight({2: _m(55.0, 6.0), 5: _m(49.94, 6.0)}, "x"), 0),
    ("pm_shortfall_slight", "not short at all",
     lambda: claims.pm_shortfall_slight({2: _m(60.0, 6.0)}, "x"), 0),
    ("sensitivity_excess_in_band", "above Case 1 over 62 % of the band (6 of 10 points)",
     lambda: claims.sensitivity_excess_in_band(_above(6), F_HZ, (4,), BAND, "x"), 1),
    ("sensitivity_excess_in_band", "above over 40 % of the band (one point is not the band)",
     lambda: claims.sensitivity_excess_in_band(_above(4), F_HZ, (4,), BAND, "x"), 0),
    ("sensitivity_excess_in_band", "equal to Case 1: no excess",
     lambda: claims.sensitivity_excess_in_band(_s(c4=0.0), F_HZ, (4,), BAND, "x"), 0),
    ("sensitivity_excess_largest_for", "Cases 4, 5 +0.5 dB over the band, Cases 2, 3 +0.49",
     lambda: claims.sensitivity_excess_largest_for(_s(c2=0.49, c3=0.49, c4=0.5, c5=0.6), F_HZ,
                                                   (4, 5), (2, 3), BAND, "x"), 1),
    ("sensitivity_excess_largest_for", "Case 3 as large as Case 4",
     lambda: claims.sensitivity_excess_largest_for(_s(c2=0.1, c3=0.5, c4=0.5, c5=0.6), F_HZ,
                                                   (4, 5), (2, 3), BAND, "x"), 0),
    ("sensitivity_excess_largest_for", "the largest, but over 40 % of the band",
     lambda: claims.sensitivity_excess_largest_for(
         {**_above(4), 2: np.ones(F_HZ.size), 5: _above(6)[4]}, F_HZ, (4, 5), (2,), BAND, "x"), 0),
    ("sensitivity_back_near", "0.29 dB left of the twin's 0.9 (a third: 0.3)",
     lambda: claims.sensitivity_back_near(_s(c6=0.29, c4=0.9), F_HZ, {6: 4}, BAND, "x"), 1),
    ("sensitivity_back_near", "0.31 dB left of 0.9",
     lambda: claims.sensitivity_back_near(_s(c6=0.31, c4=0.9), F_HZ, {6: 4}, BAND, "x"), 0),
    ("sensitivity_back_near", "below Case 1, but the twin had no excess",
     lambda: claims.sensitivity_back_near(_s(c6=-1.0, c4=0.0), F_HZ, {6: 4}, BAND, "x"), 0),
    ("sensitivity_excess_mitigated", "0.59 dB below the twin's 0.6",
     lambda: claims.sensitivity_excess_mitigated(_s(c6=0.59, c4=0.6), F_HZ, {6: 4}, BAND, "x"),
     1),
    ("sensitivity_excess_mitigated", "equal to the twin's",
     lambda: claims.sensitivity_excess_mitigated(_s(c6=0.6, c4=0.6), F_HZ, {6: 4}, BAND, "x"),
     0),
    ("sensitivity_lower_most_band", "below Case 1 at the lowest 6 of 10 points (62 %)",
     lambda: claims.sensitivity_lower_most_band(_s(c5=np.r_[[-0.01] * 6, [0.0] * 4]), F_HZ,
                                                (5,), BAND, "x"), 1),
    ("sensitivity_lower_most_band", "below at the highest 5 of 10 (49 % on a log axis)",
     lambda: claims.sensitivity_lower_most_band(_s(c5=np.r_[[0.0] * 5, [-1.0] * 5]), F_HZ, (5,),
                                                BAND, "x"), 0),
    ("harmonics_comparable", "harmonics 0.5 of |S_1| at one point of the band",
     lambda: claims.harmonics_comparable(_harmonics(0.5), F_HZ, (4,), BAND, "x"), 1),
    ("harmonics_comparable", "0.49",
     lambda: claims.harmonics_comparable(_harmonics(0.49), F_HZ, (4,), BAND, "x"), 0),
    ("sensitivity_peak_below", "peak 5.99 dB",
     lambda: claims.sensitivity_peak_below({1: np.r_[1.0, db_to_mag(5.99)]}, "x"), 1),
    ("sensitivity_peak_below", "peak 6.01 dB",
     lambda: claims.sensitivity_peak_below({1: np.r_[1.0, db_to_mag(6.01)], 2: np.ones(2)},
                                           "x"), 0),
    ("plant_collocated", "positive residues interlace",
     lambda: claims.plant_collocated(_plant()), 1),
    ("plant_collocated", "a plant that does not interlace",
     lambda: claims.plant_collocated(SimpleNamespace(
         modes=_plant().modes, zeros=lambda: np.array([500.0, 600.0]),
         interlaced=lambda: False)), 0),
    ("plant_phase_lag_below_resonance", "20.01 deg",
     lambda: claims.plant_phase_lag_below_resonance(_delay(20.01, 4000.0), 4000.0), 1),
    ("plant_phase_lag_below_resonance", "19.99 deg",
     lambda: claims.plant_phase_lag_below_resonance(_delay(19.99, 4000.0), 4000.0), 0),
    ("plant_higher_modes_above", "third mode at 2000 Hz (>=)",
     lambda: claims.plant_higher_modes_above(_plant(2000.0), hz_to_rad(2000.0)), 1),
    ("plant_higher_modes_above", "third mode at 1999 Hz",
     lambda: claims.plant_higher_modes_above(_plant(1999.0), hz_to_rad(2000.0)), 0),
    ("plant_higher_modes_above", "no higher mode",
     lambda: claims.plant_higher_modes_above(_plant(n_modes=2), hz_to_rad(2000.0)), 0),
    ("nrc_suppresses_resonance", "peak 20 dB down to -0.09 dB",
     lambda: claims.nrc_suppresses_resonance(*_modes(0.99), F_HZ, (90.0, 110.0)), 1),
    ("nrc_suppresses_resonance", "down to +0.09 dB: 19.9 dB of reduction",
     lambda: claims.nrc_suppresses_resonance(*_modes(1.01), F_HZ, (90.0, 110.0)), 0),
    ("nrc_does_not_amplify_mode", "damped peak equal to the plant's",
     lambda: claims.nrc_does_not_amplify_mode(*_modes(10.0), F_HZ, (90.0, 110.0),
                                              (150.0, 200.0)), 1),
    ("nrc_does_not_amplify_mode", "damped peak 1 % above",
     lambda: claims.nrc_does_not_amplify_mode(*_modes(10.1), F_HZ, (90.0, 110.0)), 0),
    ("nyquist_multiple", "27 us: 18.5 kHz > 6 x 3 kHz",
     lambda: claims.nyquist_multiple(27e-6, 3000.0, 6.0), 1),
    ("nyquist_multiple", "the paper's 30 us: 16.67 kHz = 5.56 x 3 kHz",
     lambda: claims.nyquist_multiple(30e-6, 3000.0, 6.0), 0),
    ("nyquist_about", "16.667 kHz about 16.66 (within 10 Hz)",
     lambda: claims.nyquist_about(30e-6, 16660.0, 10.0), 1),
    ("nyquist_about", "16.667 kHz is not 16.65",
     lambda: claims.nyquist_about(30e-6, 16650.0, 10.0), 0),
    ("share_within", "4 of 5 is 80 %", lambda: claims.share_within(_cells(4, 5), 0.8, "x"), 1),
    ("share_within", "3 of 5", lambda: claims.share_within(_cells(3, 5), 0.8, "x"), 0),
    ("table_vi_mostly_within", "23 of 28 >= 22.4",
     lambda: claims.table_vi_mostly_within(_cells(23, 28)), 1),
    ("table_vi_mostly_within", "22 of 28",
     lambda: claims.table_vi_mostly_within(_cells(22, 28)), 0),
    ("resets_above_two", "2 + 2e-9",
     lambda: claims.resets_above_two({4: 6.0, 5: 2.0 + 2e-9}, (4, 5), 80.0, "x"), 1),
    ("resets_above_two", "exactly 2 (within 1e-9)",
     lambda: claims.resets_above_two({4: 6.0, 5: 2.0 + 5e-10}, (4, 5), 80.0, "x"), 0),
    ("resets_exactly_two", "2 + 5e-10",
     lambda: claims.resets_exactly_two({6: 2.0, 7: 2.0 + 5e-10}, (6, 7), 80.0, "x"), 1),
    ("resets_exactly_two", "2 - 2e-9",
     lambda: claims.resets_exactly_two({6: 2.0, 7: 2.0 - 2e-9}, (6, 7), 80.0, "x"), 0),
    ("rms_below_baseline", "below everywhere, Case 2 tied at the printed 0.0001 um once",
     lambda: claims.rms_below_baseline(_rms(c2=[9.0, 10.00004, 9.0]), F3, "x"), 1),
    ("rms_below_baseline", "Case 2 above at one of 3 (the paper's Case 2 at 100 Hz)",
     lambda: claims.rms_below_baseline(_rms(c2=[9.0, 10.0002, 9.0]), F3, "x"), 0),
    ("rms_below_baseline", "Case 2 tied everywhere: no reduction",
     lambda: claims.rms_below_baseline(_rms(c2=[10.0] * 3), F3, "x"), 0),
    ("rms_lower_with_lead", "falling with lead",
     lambda: claims.rms_lower_with_lead(_rms(), F3, "x"), 1),
    ("rms_lower_with_lead", "Case 4 tied with Case 3 at the printed resolution",
     lambda: claims.rms_lower_with_lead(_rms(c4=[8.00004, 8.0, 8.0]), F3, "x"), 1),
    ("rms_lower_with_lead", "Case 5 above Case 4 at one frequency (the paper's 20-300 Hz)",
     lambda: claims.rms_lower_with_lead(_rms(c5=[6.0, 7.0002, 6.0]), F3, "x"), 0),
    ("rms_lower_with_lead", "Case 5 equal to Case 2 at one frequency (and above 3 and 4)",
     lambda: claims.rms_lower_with_lead(_rms(c5=[6.0, 9.0, 6.0]), F3, "x"), 0),
    ("shaping_lowers_rms", "6 < 4 and 7 < 5, tied once",
     lambda: claims.shaping_lowers_rms(_rms(c6=[6.5, 7.00003, 6.5], c7=[5.5, 5.5, 6.0]), F3,
                                       "x"), 1),
    ("shaping_lowers_rms", "7 above 5 at one of 3",
     lambda: claims.shaping_lowers_rms(_rms(c7=[5.5, 6.0002, 5.5]), F3, "x"), 0),
    ("shaping_lowers_rms", "6 tied with 4 everywhere: no reduction",
     lambda: claims.shaping_lowers_rms(_rms(c6=[7.0] * 3), F3, "x"), 0),
    ("tracking_difference_negligible", "9.99 % of the error's RMS",
     lambda: claims.tracking_difference_negligible(_traces(0.0999), "x"), 1),
    ("tracking_difference_negligible", "10.01 %",
     lambda: claims.tracking_difference_negligible(_traces(0.1001), "x"), 0),
    ("fundamental_not_degraded", "|E_1| 0.099 dB above the twin's",
     lambda: claims.fundamental_not_degraded({4: 0.3, 6: 0.3 * db_to_mag(0.099)}, {6: 4}, 80.0,
                                             "x", predicted={4: 0.3, 6: 0.31}), 1),
    ("fundamental_not_degraded", "0.101 dB",
     lambda: claims.fundamental_not_degraded({4: 0.3, 6: 0.3 * db_to_mag(0.101)}, {6: 4}, 80.0,
                                             "x"), 0),
    ("crossover_order", "325.1 > 310.5 Hz",
     lambda: claims.crossover_order({4: hz_to_rad(310.5), 5: hz_to_rad(325.1)}, 5, 4, "x"), 1),
    ("crossover_order", "equal",
     lambda: claims.crossover_order({4: hz_to_rad(310.5), 5: hz_to_rad(310.5)}, 5, 4, "x"), 0),
    ("base_linear_loops_stable", "largest real part -1e-12",
     lambda: claims.base_linear_loops_stable({1: _poles(-1e-12), 2: _poles(-5.0)}), 1),
    ("base_linear_loops_stable", "a pole on the imaginary axis (0 is not < 0)",
     lambda: claims.base_linear_loops_stable({1: _poles(-5.0), 2: _poles(0.0)}), 0),
    ("recalibration_reproduces_stored_cells", "0.099 of a tolerance",
     lambda: claims.recalibration_reproduces_stored_cells(*_recalibrated(0.099)), 1),
    ("recalibration_reproduces_stored_cells", "0.101 of a tolerance",
     lambda: claims.recalibration_reproduces_stored_cells(*_recalibrated(-0.101)), 0),
]


@pytest.mark.parametrize("name, what, call, verdict", TABLE,
                         ids=[f"{n}-{v}-{w}" for n, w, _, v in TABLE])
def test_claim_verdict(name, what, call, verdict):
    row = call()
    assert row.artefact == "claim" and row.unit == "verdict"
    assert row.value == verdict, f"{name} ({what}): {row.note}"
    assert row.note  # every verdict states its numbers


def test_every_claim_flips():
    verdict_functions = set(claims.__all__)
    covered = {}
    for name, _, _, v in TABLE:
        covered.setdefault(name, set()).add(v)
    assert set(covered) <= verdict_functions  # no stale names in the table
    missing = {n for n in verdict_functions if covered.get(n) != {0, 1}}
    assert not missing, f"claims without a case for both verdicts: {sorted(missing)}"


def test_base_linear_stability_claim_on_real_loops(stand_in_plant):
    """With DualLoops: Case 1 around the stand-in plant, and its tracking gain times 30."""
    loop = paper_case(1, plant=stand_in_plant)
    bad = rl.DualLoop(stand_in_plant, loop.damping, 30.0 * loop.tracking, check_stability=False)
    assert claims.base_linear_loops_stable({1: loop}).value == 1
    assert claims.base_linear_loops_stable({1: loop, 2: bad}).value == 0


def test_rms_claims_refuse_ragged_tables():
    with pytest.raises(ValueError, match="one value per frequency"):
        claims.rms_below_baseline(_rms(c2=[9.0, 9.0]), F3, "bad")
