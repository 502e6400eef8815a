"""Virtual experiment: measured responses, sampled characteristics, RMS, calibration, claims."""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

import resetlab as rl
from resetlab import experiment as ex
from resetlab import margins, signals
from resetlab.paper import claims, paper_case
from resetlab.paper.results import load_expected
from resetlab.units import hz_to_rad

DT = 30e-6


@pytest.fixture(scope="module")
def loops(stand_in_plant):
    plant = stand_in_plant  # conftest.py: independent of the calibrated plant
    return {k: rl.discretise(paper_case(k, plant=plant), DT) for k in (1, 4)}


# -- measured frequency responses ----------------------------------------------------------------
@pytest.mark.slow
def test_linear_measurement_equals_discrete_response(loops):
    """A linear loop's measured L, T, S are its discrete frequency response at z = e^{j w dt}."""
    dl = loops[1]
    w = hz_to_rad(np.array([15.0, 80.0, 250.0, 600.0, 1500.0]))
    m = ex.measure_responses(dl, w, settle=0.2)[0]
    L = dl.base_linear_open_loop(m.omega)
    # coherent windows leave no leakage; what remains is the transient after 0.2 s (slowest
    # closed-loop pole of this loop 66 1/s: e^-13) and rounding
    assert_allclose(m.L, L, rtol=1e-5)
    assert_allclose(m.T, L / (1 + L), rtol=1e-5)
    assert_allclose(m.S, 1 / (1 + L), rtol=1e-5)
    assert_allclose(m.E1, m.R1 - m.Y1, rtol=0, atol=1e-12)
    assert not m.has_reset and np.all(m.resets_per_period == 0)
    # the coherent frequencies moved by at most half a DFT bin
    n = np.rint(m.periods / rl.units.rad_to_hz(m.omega) / DT)
    assert np.all(np.abs(m.omega / w - 1) <= 0.5 / n + 1e-12)


def test_reset_measurement_counts_two_resets_and_is_homogeneous(loops):
    """Case 4 at 300 Hz: two resets per period; without noise the amplitude does not matter."""
    w = hz_to_rad(np.array([300.0, 400.0]))
    a, b = (ex.measure_responses(loops[4], w, amplitude=x)[0] for x in (1.0, 7.5))
    assert a.has_reset
    assert_allclose(a.resets_per_period, 2.0)
    assert not a.multiple_resets.any()
    assert_allclose(b.L, a.L, rtol=1e-9)  # homogeneous of degree one in the amplitude
    assert_allclose(b.Y1, 7.5 * a.Y1, rtol=1e-9)
    # one call with several loops equals separate calls
    both = ex.measure_responses([loops[1], loops[4]], w)
    assert_allclose(both[1].L, a.L, rtol=1e-12)
    assert a.max_resets_near(w[0]) == 2.0 and np.isnan(a.max_resets_near(hz_to_rad(50.0)))


def test_measured_resets_are_the_measurement_s_counts(loops):
    """measure_resets runs measure_responses' runs and counts the same resets: Case 4 where it
    resets six times per period and where it resets twice, the same coherent frequencies."""
    w = hz_to_rad(np.array([30.0, 80.0, 300.0]))
    (m,) = ex.measure_responses(loops[4], w, settle=0.1)
    omega, counts = ex.measure_resets(loops[4], w, settle=0.1)
    np.testing.assert_array_equal(omega, m.omega)
    np.testing.assert_array_equal(counts, m.resets_per_period)
    assert counts.max() > 2 and counts[-1] == 2.0  # multiple resets below 300 Hz, two at it
    with pytest.raises(TypeError, match="loop must be a ResetLoop"):
        ex.measure_resets([loops[4]], w)


def test_merge_sorts_and_keeps_first(loops):
    a = ex.measure_responses(loops[1], hz_to_rad(np.array([100.0, 300.0])))[0]
    b = ex.measure_responses(loops[1], hz_to_rad(np.array([200.0, 300.0])))[0]
    m = ex.merge_responses(a, b)
    assert m.omega.size == 3 and np.all(np.diff(m.omega) > 0)
    with pytest.raises(ValueError, match="same loop"):
        ex.merge_responses(a, ex.measure_responses(loops[4], a.omega)[0])
    with pytest.raises(TypeError, match="MeasuredResponse"):
        ex.merge_responses(a, "b")


def test_coherent_window():
    w, n = signals.coherent_window(hz_to_rad(np.array([80.0, 123.4])), np.array([3, 5]), DT)
    # 3 periods of 80 Hz are exactly 1250 samples; 123.4 Hz moves to a whole number of samples
    assert n[0] == 1250 and w[0] == pytest.approx(hz_to_rad(80.0), rel=1e-14)
    assert_allclose(np.array([3, 5]) / rl.units.rad_to_hz(w), n * DT, rtol=1e-14)
    with pytest.raises(ValueError, match="Nyquist"):
        signals.coherent_window(hz_to_rad(20e3), 1, DT)
    with pytest.raises(ValueError, match="periods"):
        signals.coherent_window(hz_to_rad(80.0), 0, DT)
    assert signals.whole_periods(hz_to_rad(10.0), 2, 0.5) == 5
    assert signals.whole_periods(hz_to_rad(10.0), 2, 0.0) == 2


# -- characteristics of sampled responses -----------------------------------------------------
K_L, P_L, TAU_L = 2 * np.pi * 300.0, 2 * np.pi * 2000.0, 2.0e-4


def _L(w):
    """L(s) = k e^{-s tau}/(s (s/p + 1)): phase -pi/2 - atan(w/p) - w tau in closed form."""
    s = 1j * np.asarray(w)
    return K_L * np.exp(-s * TAU_L) / (s * (s / P_L + 1))


def _first_band_exit(t_db, lo, hi):
    """First frequency in [lo, hi] where t_db leaves +-3 dB, from a fine grid and brentq."""
    g = np.geomspace(lo, hi, 200_000)
    out = np.flatnonzero(np.abs(t_db(g)) > 3.0)[0]
    level = 3.0 if t_db(g[out]) > 0 else -3.0
    return brentq(lambda x: t_db(x) - level, g[out - 1], g[out])


def test_characteristics_of_sampled_response_match_exact_crossings():
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 400))
    ch = margins.loop_margins(w, _L(w), _L(w) / (1 + _L(w)))
    wb = brentq(lambda x: abs(_L(x)) - 1, w[0], w[-1])
    wpc = brentq(lambda x: -np.pi / 2 - np.arctan(x / P_L) - x * TAU_L + np.pi, wb, w[-1])
    wc = _first_band_exit(lambda x: rl.units.mag_to_db(_L(x) / (1 + _L(x))), w[0], w[-1])
    # linear interpolation in log omega on 400 points over 2.7 decades (1.6 % steps): the
    # crossings come within about 0.05 % and the margins within 0.05 deg / 0.01 dB
    assert ch.omega_b == pytest.approx(wb, rel=5e-4)
    assert ch.phase_margin == pytest.approx(np.pi + np.angle(_L(wb)), abs=np.deg2rad(0.05))
    assert ch.omega_pc == pytest.approx(wpc, rel=5e-4)
    assert rl.units.mag_to_db(ch.gain_margin) == pytest.approx(-rl.units.mag_to_db(_L(wpc)),
                                                               abs=0.01)
    assert ch.omega_c == pytest.approx(wc, rel=1e-3)
    assert margins.crossover(w, _L(w)) == pytest.approx(ch.omega_b, rel=1e-12)
    extra = ex.refinement_frequencies(ch, 0.02, 5)
    assert extra.size == 15 and np.all(np.diff(extra) >= 0)


def test_characteristics_match_dual_loop_on_a_linear_case(stand_in_plant):
    loop = paper_case(1, plant=stand_in_plant)
    w = hz_to_rad(np.geomspace(10.0, 3000.0, 600))
    ch = margins.loop_margins(w, loop.open_loop(w), loop.complementary(w))
    m = loop.margins(w)
    # the same definitions as DualLoop.margins/bandwidth; interpolation on 0.95 % steps
    assert ch.omega_b == pytest.approx(m.omega_b, rel=1e-3)
    assert ch.phase_margin == pytest.approx(m.phase_margin, abs=np.deg2rad(0.1))
    assert ch.gain_margin == pytest.approx(m.gain_margin, rel=5e-3)
    assert ch.omega_c == pytest.approx(loop.bandwidth(w), rel=2e-3)


def test_characteristics_refuse_bad_grids():
    w = hz_to_rad(np.geomspace(10.0, 100.0, 50))  # |L| > 1 everywhere
    L = _L(w)
    with pytest.raises(ValueError, match="does not cross 0 dB"):
        margins.loop_margins(w, L, L / (1 + L))
    with pytest.raises(ValueError, match="strictly increasing"):
        margins.loop_margins(w[::-1], L, L)
    with pytest.raises(ValueError, match="points"):
        margins.loop_margins(w, L[:-1], L)


# -- RMS over whole periods -------------------------------------------------------------------
def test_rms_over_periods_of_known_signals():
    w = hz_to_rad(77.0)  # 433.5 samples per period: windows rounded to whole samples
    t, s = rl.sine_reference(w, 2.0, 0.5, DT)
    _, tri = rl.triangle_reference(w, 3.0, 0.5, DT)
    # rounding the window by at most half a sample changes the mean square by <= 1/(2N)
    assert signals.rms_over_periods(s, DT, w, 10) == pytest.approx(2.0 / np.sqrt(2), rel=2e-4)
    assert signals.rms_over_periods(tri, DT, w, 10) == pytest.approx(3.0 / np.sqrt(3), rel=2e-4)
    with pytest.raises(ValueError, match="the run holds"):
        signals.rms_over_periods(s, DT, w, 1000)
    with pytest.raises(ValueError, match="periods"):
        signals.rms_over_periods(s, DT, w, 0)
    with pytest.raises(ValueError, match="1-D"):
        signals.rms_over_periods(np.vstack([s, s]), DT, w, 1)


def test_tracking_run_is_a_triangle_from_rest(loops):
    w = hz_to_rad(50.0)
    res = ex.tracking_run(loops[1], w, 0.2, periods=2, settle=0.1)
    assert res.r.max() == pytest.approx(0.2, rel=1e-3)
    assert res.t.size == round((0.1 + 2 / 50.0) / DT)
    with pytest.raises(ValueError, match="settle"):
        ex.tracking_run(loops[1], w, 0.2, periods=2, settle=-1.0)


def test_measure_refuses_bad_inputs(loops):
    with pytest.raises(TypeError, match=r"ResetLoop \(DualLoop included\) or a DiscreteLoop"):
        ex.measure_responses([loops[1], "loop"], hz_to_rad(np.array([100.0])))
    with pytest.raises(TypeError, match="non-empty sequence"):
        ex.measure_responses([], hz_to_rad(np.array([100.0])))
    with pytest.raises(ValueError, match="Nyquist"):
        ex.measure_responses(loops[1], hz_to_rad(np.array([30e3])))
    with pytest.raises(ValueError, match="amplitude"):
        ex.measure_responses(loops[1], hz_to_rad(np.array([100.0])), amplitude=0.0)
    with pytest.raises(ValueError, match="omega"):
        ex.measure_responses(loops[1], np.array([-1.0]))
    with pytest.raises(ValueError, match="settle"):
        ex.measure_responses(loops[1], hz_to_rad(np.array([100.0])), settle=-0.1)


# -- claims --------------------------------------------------------------------------------------
def _paper_table_vii():
    rows = [e for e in load_expected("tracking") if e.artefact == "Table VII"]
    f = sorted({float(e.quantity[len("rms_error_at_"):-2]) for e in rows})
    tab = {k: np.array([next(e.value for e in rows if e.case == k
                             and e.quantity == f"rms_error_at_{x:g}hz") for x in f])
           for k in range(1, 8)}
    return tab, np.array(f)


def test_tracking_claims_on_the_papers_own_table():
    """The criteria read the words as written (resetlab.paper.claims docstrings of
    rms_below_baseline, rms_lower_with_lead and shaping_lowers_rms); the paper's own Table VII
    fails the first two (Case 2 above Case 1 at 100 Hz; Case 5 above Case 4 at 20-300 Hz)."""
    tab, f = _paper_table_vii()
    assert claims.rms_below_baseline(tab, f, "paper").value == 0
    assert claims.rms_below_baseline(tab, f, "paper", cases=(3, 4, 5, 6, 7)).value == 1
    assert claims.rms_lower_with_lead(tab, f, "paper").value == 0
    assert claims.rms_lower_with_lead(tab, f, "paper", cases=(2, 3, 5)).value == 1
    assert claims.shaping_lowers_rms(tab, f, "paper").value == 1
    # and fail when the order is reversed
    rev = {k: tab[8 - k] if k in (1, 7) else v for k, v in tab.items()}
    assert claims.rms_below_baseline(rev, f, "rev").value == 0
    with pytest.raises(ValueError, match="one value per frequency"):
        claims.rms_below_baseline({**tab, 2: tab[2][:-1]}, f, "bad")


def test_reset_and_crossover_claims():
    sim = {4: 6.0, 5: 6.0, 6: 2.0, 7: 2.0}
    assert claims.resets_above_two(sim, (4, 5), 80.0, "x").value == 1
    assert claims.resets_above_two(sim, (4, 6), 80.0, "x").value == 0
    assert claims.resets_exactly_two(sim, (6, 7), 80.0, "x").value == 1
    assert claims.resets_exactly_two({6: 2.5, 7: 2.0}, (6, 7), 80.0, "x").value == 0
    row = claims.crossover_order({4: 1950.0, 5: 2040.0}, 5, 4, "x")
    assert row.value == 1 and row.quantity == "omega_b_case5_above_case4_x"


def test_zoh_independent_check_of_linear_measurement():
    """A delay-free python-control plant in a unity loop: the measured L is its ZOH model."""
    w0, zeta = 2 * np.pi * 100.0, 0.7  # closed-loop poles s^2 + 2 zeta w0 s + w0^2: -440 1/s
    g = ct.tf([w0 ** 2], [1.0, 2 * zeta * w0, 0.0])
    loop = rl.DualLoop(g, None, ct.tf([1.0], [1.0]))
    w = hz_to_rad(np.array([30.0, 200.0, 900.0]))
    m = ex.measure_responses(loop, w, dt=DT, settle=0.1)[0]
    gd = ct.sample_system(g, DT, method="zoh")  # python-control's own ZOH, an independent route
    assert_allclose(m.L, gd(np.exp(1j * m.omega * DT)), rtol=1e-6)
