"""The paper's tuning procedure: the tuned loops meet the bounds (checked by routes the tuning
does not use) and do at least as well as Table V's controllers put onto the same bounds."""

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

from resetlab.margins import loop_margins, max_admissible_gain
from resetlab.paper import load_stage, paper_case
from resetlab.paper.tuning import tune_case
from resetlab.units import db_to_mag, deg_to_rad, hz_to_rad, mag_to_db, rad_to_deg

W = hz_to_rad(np.geomspace(10, 5000, 1500))
PM_MIN, GM_MIN = deg_to_rad(60.0), db_to_mag(6.0)


def _margins_by_scan(L, n=20000):
    """omega_b, PM, GM of the response function ``L`` over W's range, written here with numpy
    and brentq only (no resetlab.margins): omega_b the first |L| = 1 of a dense scan, PM =
    pi + angle L(j omega_b) (angle in (-pi, pi]), GM the smallest 1/|L| where Im L changes sign
    with Re L < 0 (a -180 deg crossing) above omega_b."""
    w = np.geomspace(W[0], W[-1], n)
    lw = L(w)

    def at(x):
        return complex(L(np.array([x]))[0])

    g = np.abs(lw) - 1.0
    i = int(np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0])
    wb = brentq(lambda x: abs(at(x)) - 1.0, w[i], w[i + 1], xtol=1e-12 * w[i])
    pm = np.pi + np.angle(at(wb))
    im = lw.imag
    gm = np.inf
    for k in np.flatnonzero((np.sign(im[:-1]) != np.sign(im[1:])) & (lw.real[:-1] < 0)
                            & (w[:-1] > wb)):
        x = brentq(lambda v: at(v).imag, w[k], w[k + 1], xtol=1e-12 * w[k])
        gm = min(gm, 1.0 / abs(at(x)))
    return wb, pm, gm


@pytest.fixture(scope="module")
def stage():
    return load_stage()


@pytest.fixture(scope="module")
def tuned_cases(stage):
    return {k: tune_case(k, stage, W) for k in (1, 4)}


@pytest.fixture(params=[1, 4])
def tuned(request, tuned_cases):
    return tuned_cases[request.param]


@pytest.mark.parametrize("pm_deg, gm_db", [(60.0, 6.0), (30.0, 6.0), (60.0, 9.0)])
def test_max_admissible_gain_is_on_a_bound(pm_deg, gm_db):
    """max_admissible_gain (one pass over L for many gains) against the sampled route of
    loop_margins on the same grid: one set of definitions computed by two implementations."""
    L = paper_case(1).open_loop(W)
    pm, gm = deg_to_rad(pm_deg), db_to_mag(gm_db)
    c = max_admissible_gain(W, L, pm, gm)
    ch = loop_margins(W, c * L, c * L / (1 + c * L))
    assert ch.phase_margin >= pm - 1e-9 and ch.gain_margin >= gm - 1e-9
    # one part in a million more gain breaks one of the bounds: the answer sits on it
    c2 = c * (1 + 1e-6)
    ch2 = loop_margins(W, c2 * L, c2 * L / (1 + c2 * L))
    assert ch2.phase_margin < pm or ch2.gain_margin < gm


@pytest.mark.slow
def test_tuned_margins_by_an_independent_scan(tuned):
    """The tuned loop meets PM >= 60 deg and GM >= 6 dB by _margins_by_scan (not the
    max_admissible_gain/loop_margins pair the tuning uses), and both agree."""
    wb, pm, gm = _margins_by_scan(tuned.loop.open_loop)
    # PM and GM at the bound to within the tuning's 1e-9 bisection, printed to 0.001 deg/dB
    assert rad_to_deg(pm) >= 60 - 1e-3 and mag_to_db(gm) >= 6 - 1e-3
    # two root-finders on one function at xtol 1e-12: agreement to rounding (seen 2e-13)
    assert wb == pytest.approx(tuned.margins.omega_b, rel=1e-9)
    assert pm == pytest.approx(tuned.margins.phase_margin, abs=1e-9)
    assert gm == pytest.approx(tuned.margins.gain_margin, rel=1e-9)
    tuned.loop.check_stable()


def test_tuned_linear_case_by_stability_margins(stage, tuned_cases):
    """Case 1 is rational but for the plant delay: python-control's stability_margins of the
    loop with a Pade(12) delay agrees with the tuned margins."""
    t = tuned_cases[1]
    L = ct.ss(t.loop.tracking * ct.feedback(stage.realisation(12), t.loop.damping))
    # time scaled by w0 (s = w0 s'): the polynomials stability_margins forms from the 26 states
    # overflow in rad/s, not in units of w0
    w0 = hz_to_rad(300.0)
    with np.errstate(over="ignore"):  # its 26th-order polynomials overflow far above the grid
        gms, pms, _, wpcs, wgcs, _ = ct.stability_margins(ct.ss(L.A / w0, L.B / w0, L.C, L.D),
                                                          returnall=True)
    wgcs, wpcs = np.asarray(wgcs) * w0, np.asarray(wpcs) * w0
    i = int(np.argmin(wgcs))
    # Pade(12) of the ~200 us delay is exact to 6e-11 below 5 kHz, so what remains is the two
    # root-finders' rounding: rtol 1e-7 (seen 1e-10)
    assert wgcs[i] == pytest.approx(t.margins.omega_b, rel=1e-7)
    assert pms[i] == pytest.approx(rad_to_deg(t.margins.phase_margin), abs=1e-6)
    above = (wpcs > wgcs[i]) & (wpcs < W[-1])  # below omega_b: the type-2 loop's DC crossing
    j = int(np.argmin(np.where(above, gms, np.inf)))
    assert wpcs[j] == pytest.approx(t.margins.omega_pc, rel=1e-7)
    assert gms[j] == pytest.approx(t.margins.gain_margin, rel=1e-6)
    assert pms[i] >= 60 - 1e-3 and mag_to_db(gms[j]) >= 6 - 1e-3


@pytest.mark.slow
def test_tuned_case_beats_table_v_on_the_bounds(tuned, stage):
    """Table V's controller with k_p scaled to the largest gain meeting the bounds is a point of
    the search (its start), so the tuned crossover is at least its crossover.

    Table V as printed need not meet the bounds on the calibrated plant (Case 1: PM 59.7 deg),
    so it is put on them first, by bisection on _margins_by_scan (GM scales as 1/k_p and the
    PM falls as k_p grows, so the admissible gains are an interval from 0)."""
    loop_v = paper_case(tuned.case, plant=stage)

    def admissible(c):
        _, pm, gm = _margins_by_scan(lambda w: c * loop_v.open_loop(w), n=5000)
        return pm >= PM_MIN and gm >= GM_MIN

    lo, hi = 0.5, 2.0
    assert admissible(lo) and not admissible(hi)
    while hi / lo > 1 + 1e-7:
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if admissible(mid) else (lo, mid)
    wb_v, _, _ = _margins_by_scan(lambda w: lo * loop_v.open_loop(w))
    # the search ranks candidates on the 1500-point grid, whose interpolated crossings are
    # within ~1e-5 of the refined ones (test_margins.py): 1e-3 is ample slack; the tuned
    # crossover is above by 4.7 % (Case 1) and 2.5 % (Case 4)
    assert tuned.margins.omega_b >= wb_v * (1 - 1e-3)
