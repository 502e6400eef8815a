"""resetlab.margins against python-control's stability_margins and closed forms, by both routes:
the callable one (crossings refined with Brent's method) and the sampled one (interpolation of
log|L| and the unwrapped phase, linear in log omega)."""

import control as ct
import numpy as np
import pytest

from resetlab.margins import (
    bandwidth,
    crossover,
    loop_margins,
    max_admissible_gain,
    max_gain_with_s_peak,
)

W = np.geomspace(1e-2, 1e2, 3200)  # four decades
H = np.log(W[1] / W[0])  # its spacing in log omega


def _fn(sys):
    """The vectorised callable omega -> L(j omega) of a python-control system."""
    return lambda w: sys(1j * np.asarray(w, dtype=float))


def _resonant():
    """Three phase crossovers above omega_b (1.40, 2.14, 4.99 rad/s); the smallest GM is at the
    last, on the resonance (stability_margins: GM 9.26, 30.0, 5.12)."""
    return (ct.tf([0.5], [1, 2, 1, 0]) * ct.tf([1 / 9, 2 * 0.3 / 3, 1], [1])
            * ct.tf([1], [1 / 25, 2 * 0.02 / 5, 1]))


LOOPS = {
    "k=1/(s(s+1)(s+2))": ct.tf([1.0], [1, 3, 2, 0]),
    "k=2/(s(s+1)(s+2))": ct.tf([2.0], [1, 3, 2, 0]),
    "k=4/(s(s+1)(s+2))": ct.tf([4.0], [1, 3, 2, 0]),
    "1/(s(s+1))": ct.tf([1.0], [1, 1, 0]),  # no phase crossover: GM inf
    "resonant": _resonant(),
}


def _reference(sys):
    """(omega_b, PM [rad], GM, omega_pc) by stability_margins with this module's definitions:
    the first gain crossover, and the smallest GM over the phase crossovers above it."""
    gms, pms, _, wpcs, wgcs, _ = ct.stability_margins(sys, returnall=True)
    i = int(np.argmin(wgcs))
    above = np.asarray(wpcs) > wgcs[i]
    if not np.any(above):
        return wgcs[i], np.deg2rad(pms[i]), np.inf, np.nan
    j = int(np.argmin(np.where(above, gms, np.inf)))
    return wgcs[i], np.deg2rad(pms[i]), gms[j], wpcs[j]


@pytest.mark.parametrize("name", LOOPS)
def test_callable_route_equals_stability_margins(name):
    wb, pm, gm, wpc = _reference(LOOPS[name])
    m = loop_margins(W, _fn(LOOPS[name]))
    # two root-finders on one rational function (Brent at xtol 1e-12 omega; polynomial roots):
    # agreement to rounding (seen 1e-14), so 1e-9
    assert m.omega_b == pytest.approx(wb, rel=1e-9)
    assert m.phase_margin == pytest.approx(pm, abs=1e-9)
    assert m.gain_margin == pytest.approx(gm, rel=1e-9)
    if np.isfinite(gm):
        assert m.omega_pc == pytest.approx(wpc, rel=1e-9)
    else:
        assert np.isnan(m.omega_pc)
    assert m.omega_c is None


@pytest.mark.parametrize("name", [k for k in LOOPS if k != "resonant"])
def test_sampled_route_equals_stability_margins(name):
    wb, pm, gm, wpc = _reference(LOOPS[name])
    m = loop_margins(W, LOOPS[name](1j * W))
    # interpolation linear in log omega is second order in the spacing H: the errors on these
    # smooth loops are below 0.2 H^2 = 1.7e-6 (test_sampled_route_is_second_order), so 1e-5
    assert m.omega_b == pytest.approx(wb, rel=1e-5)
    assert m.phase_margin == pytest.approx(pm, abs=1e-5)
    assert m.gain_margin == pytest.approx(gm, rel=1e-5)
    if np.isfinite(gm):
        assert m.omega_pc == pytest.approx(wpc, rel=1e-5)


def test_gain_margin_counts_only_crossovers_above_omega_b():
    # k = 10 (unstable): stability_margins' only phase crossover, sqrt(2), is below omega_b =
    # 1.80 rad/s, so by this module's definition there is none: GM inf, omega_pc nan
    L = ct.tf([10.0], [1, 3, 2, 0])
    gms, _, _, wpcs, wgcs, _ = ct.stability_margins(L, returnall=True)
    assert wpcs[0] == pytest.approx(np.sqrt(2), rel=1e-12) and wgcs[0] > wpcs[0]
    for m in (loop_margins(W, _fn(L)), loop_margins(W, L(1j * W))):
        assert m.gain_margin == np.inf and np.isnan(m.omega_pc)
        assert m.omega_b == pytest.approx(wgcs[0], rel=1e-5) and m.phase_margin < 0


def _errors(sys, n):
    w = np.geomspace(W[0], W[-1], n)
    exact, s = loop_margins(W, _fn(sys)), loop_margins(w, sys(1j * w))
    return np.array([abs(s.omega_b / exact.omega_b - 1), abs(s.phase_margin - exact.phase_margin),
                     abs(s.gain_margin / exact.gain_margin - 1),
                     abs(s.omega_pc / exact.omega_pc - 1)]), np.log(w[1] / w[0])


def test_sampled_route_is_second_order():
    """The sampled route converges to the callable one as h^2 (h the log spacing)."""
    L = LOOPS["k=1/(s(s+1)(s+2))"]
    first = None
    for n in (100, 200, 400, 800, 1600, 3200):
        err, h = _errors(L, n)
        # the constant seen is 0.02-0.08 (the curvature of log|L| and phase in log omega); the
        # errors do not fall monotonically (the interpolation error changes sign), the bound does
        assert np.all(err <= 0.2 * h**2), (n, err / h**2)
        first = err if first is None else first
    assert np.all(err < first / 300)  # 32 times denser: 1024 times smaller ideally


def test_sampled_route_converges_on_a_sharp_resonance():
    # zeta = 0.02 at 5 rad/s: a phase swing of pi over 0.04 in log omega, so the GM read on the
    # resonance needs a dense grid (1.6e-2 off at 1000 points, 2e-5 at 16000)
    errs = [_errors(_resonant(), n)[0] for n in (1000, 4000, 16000)]
    assert np.all(errs[1] < errs[0]) and np.all(errs[2] < errs[1])
    assert np.all(errs[2] < errs[0] / 100)
    assert errs[2][2] < 1e-4


def test_phase_margin_of_a_type_3_loop():
    # L = (s + 1)(s + 0.5)/(s^3 (s/100 + 1)): phase -270 deg at low frequency, rising above
    # -180 deg before the crossover; stability_margins: PM 31.85 deg at 1.334 rad/s
    L = ct.tf([1, 1.5, 0.5], [0.01, 1, 0, 0, 0])
    _, pms, _, _, wgcs, _ = ct.stability_margins(L, returnall=True)
    w = np.geomspace(1e-2, 1e3, 3000)
    m = loop_margins(w, _fn(L))
    assert m.omega_b == pytest.approx(wgcs[0], rel=1e-9)
    assert np.rad2deg(m.phase_margin) == pytest.approx(pms[0], abs=1e-6)  # once 391.85 deg
    # the sampled route too (interpolated phase, wrapped the same way)
    assert np.rad2deg(loop_margins(w, L(1j * w)).phase_margin) == pytest.approx(pms[0], abs=1e-3)


# -- crossover and bandwidth ---------------------------------------------------------------------
def test_crossover_of_an_integrator_is_exact_on_both_routes():
    # |a/s| = 1 at omega = a; log|L| is linear in log omega, so even interpolation is exact
    for a in (0.05, 1.0, 37.0):
        L = ct.tf([a], [1, 0])
        assert crossover(W, _fn(L)) == pytest.approx(a, rel=1e-12)
        assert crossover(W, L(1j * W)) == pytest.approx(a, rel=1e-12)


def test_crossover_equals_stability_margins():
    L = LOOPS["k=2/(s(s+1)(s+2))"]
    wb = _reference(L)[0]
    assert crossover(W, _fn(L)) == pytest.approx(wb, rel=1e-9)
    assert crossover(W, L(1j * W)) == pytest.approx(wb, rel=1e-5)  # as for loop_margins


@pytest.mark.parametrize("band_db", [3.0, 1.0, 0.5])
def test_bandwidth_of_a_first_order_loop(band_db):
    # L = a/s: T = a/(s + a), |T|^2 = 1/(1 + (w/a)^2) = 10^(-band/10) at w = a sqrt(10^(band/10)-1)
    a = 2.0
    T = ct.tf([a], [1, a])
    want = a * np.sqrt(10 ** (band_db / 10) - 1)
    assert bandwidth(W, _fn(T), band_db) == pytest.approx(want, rel=1e-10)  # Brent: rounding
    # sampled: second order in the grid's spacing H = 0.29 % (seen within 1.6e-6), so 1e-5
    assert bandwidth(W, T(1j * W), band_db) == pytest.approx(want, rel=1e-5)
    m = loop_margins(W, _fn(ct.tf([a], [1, 0])), _fn(T), band_db=band_db)
    assert m.omega_c == pytest.approx(want, rel=1e-10)


def test_bandwidth_leaves_the_band_upwards_on_a_peak():
    # T = w0^2/(s^2 + 2 zeta w0 s + w0^2) peaks at +14 dB; with u = (w/w0)^2, |T|^-2 =
    # (1 - u)^2 + 4 zeta^2 u = 10^(-0.3) at the first exit, above +3 dB: the smaller root of
    # u^2 + (4 zeta^2 - 2) u + 1 - 10^(-0.3) = 0
    w0, zeta = 1.5, 0.1
    T = ct.tf([w0**2], [1, 2 * zeta * w0, w0**2])
    b = 4 * zeta**2 - 2
    u = (-b - np.sqrt(b * b - 4 * (1 - 10 ** -0.3))) / 2
    want = w0 * np.sqrt(u)
    assert 20 * np.log10(abs(T(1j * want))) == pytest.approx(3.0, abs=1e-9)
    assert bandwidth(W, _fn(T)) == pytest.approx(want, rel=1e-10)
    assert bandwidth(W, T(1j * W)) == pytest.approx(want, rel=1e-5)  # as above (seen 2.8e-6)


# -- max_admissible_gain -------------------------------------------------------------------------
def _pm_gain_closed_form(pm):
    """c with PM(c L0) = pm for L0 = 1/(s(s+1)(s+2)): the phase is -pi/2 - atan w - atan(w/2),
    so atan w + atan(w/2) = pi/2 - pm gives (cot pm/2) w^2 + 1.5 w - cot pm = 0, and
    c = 1/|L0(j w)| = w sqrt(1 + w^2) sqrt(4 + w^2)."""
    q = 1 / np.tan(pm)
    w = (-1.5 + np.sqrt(2.25 + 2 * q * q)) / q
    return w * np.sqrt(1 + w * w) * np.sqrt(4 + w * w)


@pytest.mark.parametrize("pm_deg, gm_db, binding", [
    (60.0, 6.0, "pm"),  # c_pm = 0.78, c_gm = 3.0
    (30.0, 6.0, "pm"),  # c_pm = 2.17
    (10.0, 6.0, "gm"),  # c_pm = 4.21 > c_gm = 3.0
    (30.0, 12.0, "gm"),  # c_gm = 1.5 < c_pm = 2.17
])
@pytest.mark.slow
def test_max_admissible_gain_sits_on_the_binding_bound(pm_deg, gm_db, binding):
    L0 = ct.tf([1.0], [1, 3, 2, 0])
    pm_min, gm_min = np.deg2rad(pm_deg), 10 ** (gm_db / 20)
    c_pm, c_gm = _pm_gain_closed_form(pm_min), 6.0 / gm_min  # |L0(j sqrt 2)| = 1/6
    assert (c_pm < c_gm) == (binding == "pm")
    c = max_admissible_gain(W, L0(1j * W), pm_min, gm_min)
    # the sampled definitions on the 3200-point grid: 1e-5 as for loop_margins' sampled route
    assert c == pytest.approx(min(c_pm, c_gm), rel=1e-5)
    m = loop_margins(W, lambda w: c * L0(1j * w))  # refined margins of c L
    if binding == "pm":
        assert m.phase_margin == pytest.approx(pm_min, abs=1e-5)
        assert m.gain_margin > gm_min * (1 + 1e-3)
    else:
        assert m.gain_margin == pytest.approx(gm_min, rel=1e-5)
        assert m.phase_margin > pm_min + 1e-3


def test_max_admissible_gain_keeps_one_crossover():
    # a resonance peaking above 0 dB after the crossover: with loose bounds (PM >= 1 deg, GM >=
    # 0 dB) the largest gain keeps the peak (sampled) just below 0 dB
    L = ct.tf([1], [1, 1, 0]) * ct.tf([1], [1 / 25, 2 * 0.01 / 5, 1])
    lw = L(1j * W)
    c = max_admissible_gain(W, lw, np.deg2rad(1.0), 1.0)
    wb = crossover(W, c * lw)
    peak = np.abs(lw[W > wb]).max()
    assert c == pytest.approx(1 / peak, rel=1e-8)  # the bisection stops at 1e-9
    assert np.abs(c * (1 + 1e-6) * lw[W > wb]).max() > 1


def test_max_admissible_gain_limits():
    L = ct.tf([1.0], [1, 1, 0])  # PM falls towards 0 as the gain grows, no phase crossover
    assert max_admissible_gain(W, L(1j * W), np.deg2rad(179.0), 2.0) == 0.0  # none admissible
    # PM at c = 100 is 5.7 deg: the whole scan is admissible and c_max is returned
    assert max_admissible_gain(W, L(1j * W), np.deg2rad(1.0), 2.0) == 100.0
    assert max_admissible_gain(W, L(1j * W), np.deg2rad(1.0), 2.0, c_max=10.0) == 10.0


# -- refusals ------------------------------------------------------------------------------------
_L = ct.tf([1.0], [1, 3, 2, 0])


@pytest.mark.parametrize("omega, values, match", [
    (W[::-1], _L(1j * W[::-1]), "strictly increasing grid of at least 2"),
    (W[:1], _L(1j * W[:1]), "strictly increasing grid of at least 2"),
    (np.r_[W[:5], W[4:]], _L(1j * np.r_[W[:5], W[4:]]), "strictly increasing"),  # a repeat
    (np.r_[-1.0, W], np.r_[1.0, _L(1j * W)], "omega must be finite and > 0"),
    (W, _L(1j * W)[:-1], "L must have omega's 3200 points; got 3199"),
    (W, np.r_[0.0, _L(1j * W[1:])], "L must be finite and non-zero"),
    (W, np.r_[np.nan, _L(1j * W[1:])], "L must be finite and non-zero"),
])
def test_bad_grids_are_refused(omega, values, match):
    for fn in (loop_margins, crossover, lambda w, v: max_admissible_gain(w, v, 0.5, 2.0)):
        with pytest.raises(ValueError, match=match):
            fn(omega, values)


def test_a_grid_without_the_crossover_is_refused():
    w = W[:100]  # up to 0.013 rad/s: |L| > 37 on all of it
    for fn in (loop_margins, crossover):
        with pytest.raises(ValueError, match=r"does not cross 0 dB on omega in .*widen the grid"):
            fn(w, _L(1j * w))
        with pytest.raises(ValueError, match="does not cross 0 dB"):
            fn(w, _fn(_L))


def test_bandwidth_refusals():
    T = ct.tf([2.0], [1, 2.0])
    with pytest.raises(ValueError, match=r"band_db must be > 0 \[dB\]"):
        bandwidth(W, _fn(T), 0.0)
    with pytest.raises(ValueError, match=r"outside \+-3 dB at omega\[0\]"):
        bandwidth(W[W > 10], _fn(T))  # the grid starts above the bandwidth
    with pytest.raises(ValueError, match="stays within"):
        bandwidth(W[W < 1], _fn(T))
    with pytest.raises(ValueError, match="T must have omega's"):
        loop_margins(W, _fn(ct.tf([2.0], [1, 0])), T(1j * W)[:-2])


def test_max_gain_with_s_peak_is_the_largest_gain_within_every_bound():
    """Checked by brute force: at the gain the sampled |S| peak is within its bound and PM, GM
    within theirs; a relative 1e-6 more breaks the |S| bound (the one that stops it)."""
    w = np.geomspace(0.01, 100.0, 2000)
    L = ct.tf([1.0], [1.0, 1.0, 0.0])(1j * w)
    pm, gm = np.deg2rad(45.0), 1.0
    for s_max in (1.3, 1.5):
        c, limit = max_gain_with_s_peak(w, L, pm, gm, s_max)
        assert limit == "s_peak" and 0 < c < max_admissible_gain(w, L, pm, gm)
        assert np.abs(1.0 / (1.0 + c * L)).max() <= s_max
        assert np.abs(1.0 / (1.0 + c * (1 + 1e-6) * L)).max() > s_max
        m = loop_margins(w, c * L)
        assert m.phase_margin >= pm and m.gain_margin >= gm
    # a loose |S| bound leaves the PM limit of max_admissible_gain, named
    c, limit = max_gain_with_s_peak(w, L, pm, gm, 10.0)
    assert (c, limit) == (max_admissible_gain(w, L, pm, gm), "pm")
    # no admissible gain at all
    assert max_gain_with_s_peak(w, L, np.deg2rad(95.0), gm, 1.5) == (0.0, "")
