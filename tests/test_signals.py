"""resetlab.signals: the mathematics of RMS, zero crossings, Fourier coefficients, references and
the one steady-state window rule, on signals whose answers are known in closed form."""

import re

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import resetlab as rl
from resetlab import signals
from resetlab.units import hz_to_rad

# 50 Hz at dt = 0.1 ms: 200 samples per period exactly, so whole periods are whole windows
DT = 1e-4
W50 = hz_to_rad(50.0)
# the message names the value; numpy >= 2 prints a numpy scalar as np.float64(nan)
NAN_AT_1 = r"x must be finite; got (np\.float64\()?nan\)? at index 1"


def _t(n, dt=DT):
    return np.arange(n) * dt


# -- rms -----------------------------------------------------------------------------------------
def test_rms_of_known_signals():
    assert signals.rms([3.0, 4.0]) == pytest.approx(np.sqrt(12.5), rel=1e-15)
    assert signals.rms(np.full(7, -2.0)) == 2.0
    # over whole periods sum sin^2 = N/2 exactly (discrete orthogonality, N > 2): rounding only
    t = _t(600)
    assert signals.rms(3.0 * np.sin(W50 * t + 0.4)) == pytest.approx(3.0 / np.sqrt(2), rel=1e-13)


@pytest.mark.parametrize("x, exc, match", [
    ([1.0, np.nan], ValueError, NAN_AT_1),
    ([], ValueError, "non-empty 1-D"),
    (np.ones((2, 3)), ValueError, r"1-D array; got shape \(2, 3\)"),
    (["a"], TypeError, "real numbers"),
])
def test_rms_refuses(x, exc, match):
    with pytest.raises(exc, match=match):
        signals.rms(x)


# -- sign changes ------------------------------------------------------------------------------
@pytest.mark.parametrize("x, want", [
    ([1.0, 0.0, -1.0, -2.0, 3.0], [2, 4]),  # the docstring's example
    ([1.0, 0.0, -1.0], [2]),  # through an exact zero: one crossing, at the first opposite sample
    ([1.0, 0.0, 1.0], []),  # touching zero and returning: none
    ([-1.0, 0.0, 0.0, 0.0, 2.0], [4]),  # a run of zeros carries the last sign
    ([0.0, 0.0, 1.0, -1.0], [3]),  # leading zeros have no sign to change from
    ([0.0, 0.0, 0.0], []),
    ([2.0], []),
])
def test_sign_changes_with_exact_zeros(x, want):
    assert_array_equal(signals.sign_changes(x), want)


def _sign_changes_by_loop(x):
    """Reference: walk the samples, remembering the last non-zero sign."""
    out, last = [], 0.0
    for k, v in enumerate(x):
        s = np.sign(v)
        if s != 0:
            if last != 0 and s != last:
                out.append(k)
            last = s
    return out


def test_sign_changes_equal_a_plain_loop(rng):
    for _ in range(50):
        x = rng.choice([-1.5, 0.0, 0.0, 2.0], size=int(rng.integers(1, 40)))
        assert signals.sign_changes(x).tolist() == _sign_changes_by_loop(x)


@pytest.mark.parametrize("x, plain, periodic", [
    ([1.0, -1.0, 1.0, -1.0], 3, 4),  # the wrap-around -1 -> 1 counts when periodic
    ([1.0, 0.0, -1.0, 0.0], 1, 2),  # zeros at the wrap carry the sign too
    ([1.0, 0.0, 1.0, 0.0], 0, 0),
    ([0.0, 0.0, 0.0], 0, 0),
])
def test_count_sign_changes_periodic(x, plain, periodic):
    assert signals.count_sign_changes(x) == plain
    assert signals.count_sign_changes(x, periodic=True) == periodic


def test_count_sign_changes_of_a_sampled_period():
    # m periods of N samples, phase half a sample: one crossing falls between the last sample and
    # the first (the wrap), so the periodic count is 2 m and the plain one 2 m - 1
    n, m = 200, 3
    x = np.sin(2 * np.pi * m * (np.arange(n * m) + 0.5) / (n * m))
    assert signals.count_sign_changes(x, periodic=True) == 2 * m
    assert signals.count_sign_changes(x) == 2 * m - 1


# -- Fourier coefficients ----------------------------------------------------------------------
def test_fourier_coefficient_of_known_sines():
    t = _t(400)  # two whole periods of 50 Hz
    x = (0.7 + 2.0 * np.sin(W50 * t + 0.5) + np.cos(2 * W50 * t)
         + 0.3 * np.sin(3 * W50 * t - 1.0))
    # x ~ |c| sin(n w t + angle c): a cosine is sin(. + pi/2), so c_2 = j; the DC does not enter.
    # Discrete orthogonality over whole periods is exact for harmonics below N/2: rounding only
    want = {1: 2.0 * np.exp(0.5j), 2: 1j, 3: 0.3 * np.exp(-1j), 4: 0.0}
    for n, c in want.items():
        assert abs(signals.fourier_coefficient(x, t, W50, n) - c) < 1e-12, n
    assert isinstance(signals.fourier_coefficient(x, t, W50), complex)


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"x": [0.0, np.nan, 1.0]}, ValueError, NAN_AT_1),
    ({"t": [0.0, np.inf, 2.0]}, ValueError, "t must be finite"),
    ({"omega": -1.0}, ValueError, r"omega must be > 0 \[rad/s\]; got -1.0"),
    ({"omega": 0.0}, ValueError, "omega must be > 0"),
    ({"omega": np.nan}, ValueError, "omega must be finite"),
    ({"n": 0}, ValueError, "n must be a positive integer"),
    ({"n": True}, ValueError, "n must be a positive integer"),
    ({"t": [0.0, 1.0]}, ValueError, "same length; got 3 and 2"),
])
def test_fourier_coefficient_refuses(kwargs, exc, match):
    args = {"x": [0.0, 1.0, 0.0], "t": [0.0, 1.0, 2.0], "omega": 1.0, "n": 1, **kwargs}
    with pytest.raises(exc, match=match):
        signals.fourier_coefficient(**args)


# -- references ----------------------------------------------------------------------------------
def test_sine_reference_is_exact():
    t, r = rl.sine_reference(W50, 2.0, 0.1, DT, phase=0.3)
    assert t.size == 1000 and t[1] == DT
    assert_array_equal(t, np.arange(1000) * DT)
    assert_allclose(r, 2.0 * np.sin(W50 * t + 0.3), rtol=1e-15)


def test_triangle_reference_is_the_arcsine_of_a_sine():
    t, tri = rl.triangle_reference(W50, 2.0, 0.1, DT)
    # the triangle in phase with sin: (2 A/pi) asin(sin(w t)). asin is ill-conditioned at the
    # peaks (error ~ sqrt(2 eps) ~ 2e-8 of A there), hence atol 1e-7 A
    assert_allclose(tri, (2 * 2.0 / np.pi) * np.arcsin(np.sin(W50 * t)), rtol=0, atol=2e-7)
    assert tri[0] == 0.0 and tri[1] > 0
    assert tri[50] == pytest.approx(2.0, rel=1e-12)  # a quarter period: 50 samples
    assert_allclose(tri[100:1000], -tri[0:900], atol=1e-12)  # half-wave symmetry
    assert abs(np.mean(tri)) < 1e-12  # 5 whole periods: zero mean


@pytest.mark.parametrize("fn", [rl.sine_reference, rl.triangle_reference])
def test_references_refuse(fn):
    with pytest.raises(ValueError, match="below the Nyquist"):
        fn(hz_to_rad(5000.0), 1.0, 0.1, DT)  # exactly at Nyquist: refused
    with pytest.raises(ValueError, match="omega must be > 0"):
        fn(-1.0, 1.0, 0.1, DT)
    with pytest.raises(ValueError, match="amplitude must be finite"):
        fn(W50, np.nan, 0.1, DT)
    with pytest.raises(ValueError, match="fewer than 2 samples"):
        fn(W50, 1.0, 1.4 * DT, DT)
    with pytest.raises(ValueError, match="dt must be > 0"):
        fn(W50, 1.0, 0.1, 0.0)


# -- windows -------------------------------------------------------------------------------------
@pytest.mark.parametrize("f_hz, min_periods, min_time, want", [
    (10.0, 2, 0.5, 5),  # 0.5 s of 10 Hz: exactly 5 periods (no round-up on the exact value)
    (10.0, 2, 0.0, 2),
    (10.0, 1, 0.501, 6),  # a bit more time: one more period
    (10.0, 7, 0.5, 7),  # min_periods dominates
    (3.0, 1, 1.0, 3),
])
def test_whole_periods(f_hz, min_periods, min_time, want):
    assert signals.whole_periods(hz_to_rad(f_hz), min_periods, min_time) == want


def test_whole_periods_refuses():
    with pytest.raises(ValueError, match=r"min_time must be >= 0 \[s\]; got -1.0"):
        signals.whole_periods(1.0, 1, -1.0)
    with pytest.raises(ValueError, match="min_periods must be an integer >= 1; got 0"):
        signals.whole_periods(1.0, 0)
    with pytest.raises(ValueError, match="min_periods must be an integer >= 1; got 1.5"):
        signals.whole_periods(1.0, 1.5)
    with pytest.raises(ValueError, match="omega must be > 0"):
        signals.whole_periods(-1.0)


def test_coherent_window_is_exact(rng):
    dt = 30e-6
    w = hz_to_rad(rng.uniform(10.0, 5000.0, 40))
    m = rng.integers(1, 20, 40)
    wc, n = signals.coherent_window(w, m, dt)
    # m periods of the moved frequency are n samples: exact up to rounding
    assert_allclose(m / rl.units.rad_to_hz(wc), n * dt, rtol=1e-13)
    # moved by at most half a DFT bin (the rounding of n)
    assert np.all(np.abs(wc / w - 1) <= 0.5 / n + 1e-15)
    assert n.dtype.kind == "i"


def test_coherent_window_has_no_leakage():
    dt = 30e-6
    (wc,), (n,) = signals.coherent_window(hz_to_rad(np.array([123.4])), np.array([3]), dt)
    t = np.arange(n) * dt
    # at the moved frequency the window holds whole periods: the coefficient is exact
    assert abs(signals.fourier_coefficient(np.sin(wc * t + 0.2), t, wc) - np.exp(0.2j)) < 1e-12
    # at the asked-for frequency (moved by 4.6e-4) the same window leaks: the move matters
    w = hz_to_rad(123.4)
    assert abs(signals.fourier_coefficient(np.sin(w * t + 0.2), t, w) - np.exp(0.2j)) > 1e-4


def test_coherent_window_refuses():
    with pytest.raises(ValueError, match="Nyquist"):
        signals.coherent_window(hz_to_rad(20e3), 1, 30e-6)
    with pytest.raises(ValueError, match="periods must be integers >= 1; got 0"):
        signals.coherent_window(hz_to_rad(80.0), 0, 30e-6)
    with pytest.raises(ValueError, match="periods must be integers >= 1; got 2.0"):
        signals.coherent_window(hz_to_rad(80.0), 2.0, 30e-6)
    with pytest.raises(ValueError, match="omega must be finite and > 0"):
        signals.coherent_window(-1.0, 1, 30e-6)


@pytest.mark.parametrize("kwargs, want", [
    ({}, (slice(0, 1000), 10)),  # every whole period of the run
    ({"settle_periods": 2.5}, (slice(300, 1000), 7)),  # 7 whole periods fit after 250 samples
    ({"periods": 3}, (slice(700, 1000), 3)),  # always end-aligned
    ({"periods": 3, "settle_periods": 7}, (slice(700, 1000), 3)),  # settling just fits
])
def test_steady_window_is_end_aligned(kwargs, want):
    # 10 Hz at 1 ms: 100 samples per period, 1000 samples
    assert signals.steady_window(1000, 1e-3, hz_to_rad(10.0), **kwargs) == want


def test_steady_window_rounds_periods_to_whole_samples():
    # 77 Hz at 30 us: 432.9 samples per period; two periods are 865.8 -> 866 samples
    window, periods = signals.steady_window(5000, 30e-6, hz_to_rad(77.0), periods=2)
    assert (window.start, window.stop, periods) == (5000 - 866, 5000, 2)


@pytest.mark.parametrize("args, kwargs, match", [
    ((1000, 1e-3, hz_to_rad(10.0)), {"periods": 11}, "the run holds 1000 after"),
    ((1000, 1e-3, hz_to_rad(10.0)), {"periods": 3, "settle_periods": 7.5}, "the run holds 250"),
    ((1000, 1e-3, hz_to_rad(10.0)), {"settle_periods": 10}, "holds no whole period"),
    ((1000, 1e-3, hz_to_rad(10.0)), {"settle_periods": -1.0}, "settle_periods must be >= 0"),
    ((1000, 1e-3, hz_to_rad(10.0)), {"periods": 0}, "periods must be an integer >= 1"),
    ((1, 1e-3, hz_to_rad(10.0)), {}, "n_samples must be an integer >= 2"),
    ((1000, 1e-3, 0.0), {}, "omega must be > 0"),
    ((1000, 0.0, 1.0), {}, "dt must be > 0"),
    # a period of 1.4 samples: one period rounds to 1 sample, too short for a window
    ((1000, 1e-3, 2 * np.pi / 1.4e-3), {"periods": 1}, r"need 2 <= window"),
])
def test_steady_window_refuses(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        signals.steady_window(*args, **kwargs)


def test_rms_over_periods_reads_only_the_last_periods(rng):
    # 1000 samples of noise, then 5 whole periods of a 3.0 sine: the last 5 periods are the sine
    x = np.concatenate([1e3 * rng.standard_normal(1000), 3.0 * np.sin(W50 * _t(1000) + 0.1)])
    assert signals.rms_over_periods(x, DT, W50, 5) == pytest.approx(3 / np.sqrt(2), rel=1e-13)
    assert signals.rms_over_periods(x, DT, W50, 6) > 10.0  # one period more reaches the noise


# -- statistics of a simulated run -------------------------------------------------------------
def _element_run(third=0.0, periods=20, phase=0.1):
    """A Clegg integrator driven by sin(w t + p) + third sin(3 (w t + p)) at 50 Hz."""
    th = W50 * _t(200 * periods) + phase
    return rl.simulate_reset_element(rl.clegg(), np.sin(th) + third * np.sin(3 * th), DT)


def test_harmonics_of_a_run_are_its_input_coefficients():
    res = _element_run(third=-0.5)
    # e is the input: over the end-aligned whole periods the coefficients are exact (rounding)
    assert abs(rl.harmonic(res, W50, 1, "e") - np.exp(0.1j)) < 1e-12
    assert abs(rl.harmonic(res, W50, 3, "e") + 0.5 * np.exp(0.3j)) < 1e-12
    assert abs(rl.harmonic(res, W50, 2, "e")) < 1e-12
    assert abs(rl.harmonic(res, W50, 1, "y")) == 0.0  # the element alone: y = 0


def test_mean_resets_per_period_counts_every_crossing():
    # sin x - 0.5 sin 3x = sin x (2 sin^2 x - 1/2): zero where sin x = 0 or sin^2 x = 1/4, six
    # crossings per period; a plain sine has two. A Clegg integrator resets at each of them
    for third, want in ((0.0, 2.0), (-0.5, 6.0), (0.5, 2.0)):
        res = _element_run(third=third)
        assert rl.mean_resets_per_period(res, W50) == want
        window, periods = signals.steady_window(res.t.size, DT, W50, settle_periods=5)
        assert signals.count_sign_changes(res.e[window], periodic=True) == want * periods


def test_harmonic_of_a_tiny_linear_loop_is_its_discrete_response():
    """A delay-free second-order plant in a unity loop: y/r at 50 Hz is the discrete T."""
    w0, zeta = hz_to_rad(100.0), 0.7  # closed-loop poles at -440 1/s
    loop = rl.DualLoop(ct.tf([w0**2], [1.0, 2 * zeta * w0, 0.0]), None, ct.tf([1.0], [1.0]))
    dl = rl.discretise(loop, DT)
    _, r = rl.sine_reference(W50, 1.0, 0.5, DT)
    res = rl.simulate(dl, r)
    L = dl.base_linear_open_loop(np.array([W50]))[0]
    ratio = rl.harmonic(res, W50, signal="y", settle_periods=10) / rl.harmonic(res, W50,
                                                                             signal="r")
    # after 10 periods (0.2 s) the transient is e^-88 of its start: rounding only
    assert abs(ratio - L / (1 + L)) < 1e-10
    with pytest.raises(ValueError, match=re.escape("linear loop (reset=None)")):
        rl.mean_resets_per_period(res, W50)


def test_statistics_of_a_tiny_reset_loop():
    """A FORE (A_rho = 0) in the same unity loop: its trigger e crosses zero twice a period,
    and mean_resets_per_period counts the resets the kernel recorded in the window."""
    w0, zeta, wr = hz_to_rad(100.0), 0.7, hz_to_rad(300.0)
    fore = rl.ResetElement(-wr, wr, 1.0, 0.0, 0.0)
    loop = rl.DualLoop(ct.tf([w0**2], [1.0, 2 * zeta * w0, 0.0]), None, ct.tf([1.0], [1.0]),
                       reset=fore)
    _, r = rl.sine_reference(W50, 1.0, 0.5, DT)
    res = rl.simulate(loop, r, DT)
    window, periods = signals.steady_window(res.t.size, DT, W50, settle_periods=5)
    inside = (res.reset_indices >= window.start) & (res.reset_indices < window.stop)
    assert rl.mean_resets_per_period(res, W50) == np.count_nonzero(inside) / periods == 2.0
    assert signals.count_sign_changes(res.e_s[window], periodic=True) == 2 * periods
    # the simulated first-harmonic sensitivity near the describing-function one (the HOSIDF
    # neglects e's higher harmonics: seen 1.8 % here)
    s_sim = rl.harmonic(res, W50, signal="e") / rl.harmonic(res, W50, signal="r")
    assert abs(s_sim / loop.sensitivity([W50])[0] - 1) < 0.05


def test_run_statistics_refuse():
    res = _element_run(periods=2)
    with pytest.raises(ValueError, match="signal must be one of"):
        rl.harmonic(res, W50, signal="x")
    with pytest.raises(ValueError, match="n \\* omega=.* must be below the Nyquist"):
        rl.harmonic(res, W50, n=101)  # 101 x 50 Hz > 5 kHz
    with pytest.raises(ValueError, match="holds no whole period"):
        rl.harmonic(res, W50, settle_periods=5)
    with pytest.raises(TypeError, match="result must be a SimulationResult; got dict"):
        rl.mean_resets_per_period({"t": res.t}, W50)
