"""resetlab.noise: generated noise against its spectrum, by routes that do not share its code.

Spectra are estimated with ``scipy.signal.welch`` (Hann, 50 % overlap, one-sided density:
the module's convention). Every statistical tolerance is four standard errors, computed from
the spectrum and the record (a seed that is not special passes with near certainty, and a
wrong factor of the PSD, even 2 % in the white part, fails):

- A band power summed from Welch bins has a relative standard error of about
  ``c/sqrt(B T)`` (``B`` the band [Hz], ``T`` the record [s]: ``K`` segments of ``bins``
  bins make ``K bins ~ 2 B T`` estimates, Hann's overlapping segments and neighbouring bins
  correlated so that they count about half), ``c = sqrt(N sum S_j^2)/sum S_j >= 1`` for the
  spectrum's shape over the band's ``N`` bins. Checked over 12 seeds while writing these
  tests: the standardised errors had a spread of 0.85-1.2.
- The mean square of the whole circular record (``n`` a power of two) is
  ``sum_k |X_k|^2 |H_k|^2/m^2`` with independent ``|X_k|^2/m ~ Exp(1)``: its standard
  deviation is ``sqrt(sum_k (S_k df)^2 + (S_N df)^2/2)``, exactly.

The records: 2^22 samples at 30 us (126 s) resolve 10 Hz - 10 kHz to within a few percent;
0.1 - 10 Hz needs hours of record (``B T`` again), so the same absolute spectrum is also
drawn at 5 ms, 2^21 samples (2.9 h), which its Welch estimate resolves to a few percent.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.integrate import quad
from scipy.signal import welch

from resetlab.noise import NoiseSpectrum, noise_from_psd

DT = 30e-6
#: White 1 unit RMS over 0..16.7 kHz plus 1/f with its corner at 1 kHz: flicker dominates
#: below the corner, white above it, and each part carries about half the variance.
SPEC = NoiseSpectrum(1.0, dt=DT, flicker_corner_hz=1e3)

RECORDS = {  # name: (dt [s], samples, Welch segment, bands [Hz])
    "30 us": (DT, 1 << 22, 1 << 20, [(10.0, 100.0), (100.0, 1e3), (1e3, 1e4), (0.1, 1.0),
                                     (1.0, 10.0)]),
    "5 ms": (5e-3, 1 << 21, 1 << 14, [(0.1, 1.0), (1.0, 10.0), (10.0, 100.0)]),
}


@pytest.fixture(scope="module")
def welch_of():
    """Welch PSD of each record, computed once: name -> (f [Hz], Pxx [units^2/Hz], T [s])."""
    cache = {}

    def get(name):
        if name not in cache:
            dt, n, seg, _ = RECORDS[name]
            y = noise_from_psd(SPEC, n, dt, seed=20260301)
            f, p = welch(y, fs=1.0 / dt, nperseg=seg)
            cache[name] = (f, p, n * dt)
        return cache[name]

    return get


@pytest.mark.slow
@pytest.mark.parametrize("name, band", [(k, b) for k, v in RECORDS.items() for b in v[3]])
def test_welch_band_power_matches_the_spectrum(welch_of, name, band):
    """The Welch band power (bins whose centre is in the band) equals the integral of the
    PSD over those bins' cells (``NoiseSpectrum.rms``) within four standard errors: a few
    percent at most in 10 Hz - 10 kHz on the 30 us record (4.6, 1.3 and 0.4 % per decade) and in
    0.1 - 10 Hz on the 5 ms one (5 % and 1.6 %); the 30 us record, 2 min long, checks
    0.1 - 1 Hz to 46 % and 1 - 10 Hz to 15 % only."""
    f, p, T = welch_of(name)
    df = f[1] - f[0]
    a, b = band
    j = (f >= a) & (f < b)
    estimate = np.sum(p[j]) * df
    expected = SPEC.rms(f[j][0] - df / 2, f[j][-1] + df / 2) ** 2
    s = SPEC(f[j])
    shape = np.sqrt(j.sum() * np.sum(s**2)) / np.sum(s)
    tol = 4 * shape / np.sqrt((b - a) * T)
    assert estimate == pytest.approx(expected, rel=tol)
    if name == "5 ms" or a >= 10.0:
        assert tol < 0.06  # "within a few percent" holds where the record resolves it


@pytest.mark.slow
def test_flicker_slope_is_minus_one(welch_of):
    """In 1-10 Hz, two to three decades below the corner, the least-squares slope of log PSD
    against log f of the 5 ms record's Welch estimate is -1 +- 0.05, and equals the slope
    of the spectrum itself over the same bins (-0.995) within 0.025: four standard errors
    of the slope, ``(1/sqrt(B T))/std(ln f) ~ 0.006`` (the mean of log of an averaged
    periodogram is biased by a constant, which does not change a slope)."""
    f, p, _ = welch_of("5 ms")
    j = (f >= 1.0) & (f < 10.0)
    slope = np.polyfit(np.log(f[j]), np.log(p[j]), 1)[0]
    exact = np.polyfit(np.log(f[j]), np.log(SPEC(f[j])), 1)[0]
    assert exact == pytest.approx(-0.995, abs=0.001)
    assert slope == pytest.approx(-1.0, abs=0.05)
    assert slope == pytest.approx(exact, abs=0.025)


def _bin_variance(spec, m, dt):
    """Expected mean square and its standard deviation for a record of m = 2^k samples: the
    module's midpoint sum over the FFT bins and the exact chi-square spread."""
    df = 1.0 / (m * dt)
    s = spec(np.fft.rfftfreq(m, dt)[1:])
    cells = s * df
    cells[-1] /= 2  # the Nyquist bin's cell is half as wide
    spread = np.sqrt(np.sum((s[:-1] * df) ** 2) + (s[-1] * df) ** 2 / 2)
    return np.sum(cells), spread, df


@pytest.mark.parametrize("spec", [
    NoiseSpectrum(0.3, dt=DT),
    NoiseSpectrum(0.3, dt=DT, flicker_corner_hz=1.0),  # the study's sensor noise, in nm
    SPEC,
], ids=["white", "white + 1/f at 1 Hz", "white + 1/f at 1 kHz"])
@pytest.mark.slow
def test_variance_is_the_integral_of_the_psd(spec):
    """The record's mean square (2^20 samples, the whole circular record) equals the PSD's
    integral from half the lowest bin to Nyquist within four of its exact standard
    deviations (0.14 % for white noise; 4 % with the 1 kHz corner, where 1/f puts its
    variance in the lowest bins) plus the midpoint rule's own error (0.3 % there, nil for
    white). The mean square, not ``numpy.var``: the DC bin is 0, so the record's mean is 0."""
    m = 1 << 20
    y = spec.sample(m, 11)
    expected, spread, df = _bin_variance(spec, m, DT)
    integral = spec.rms(df / 2) ** 2
    rule = abs(expected - integral)
    if spec.flicker_corner_hz == 0:
        assert rule <= 1e-12 * integral
    assert rule <= 4e-3 * integral
    assert abs(np.mean(y**2) - expected) <= 4 * spread
    assert abs(np.mean(y**2) - integral) <= 4 * spread + rule
    assert abs(np.mean(y)) <= 1e-12 * np.std(y)


def test_white_spectrum_is_numpys_white_noise():
    """``S = 2 sigma^2 dt`` shapes every bin by exactly sigma: the draw is numpy's seeded
    white noise itself, less its mean over the FFT length (to rounding), for any length
    (truncated from the next power of two); its variance is sigma^2 within four standard
    errors, sqrt(2/n) relative, as is numpy's own draw."""
    sigma, n = 0.5, 100_000
    m = 1 << 17
    spec = NoiseSpectrum(sigma, dt=DT)
    x = sigma * np.random.default_rng(42).standard_normal(m)
    y = spec.sample(n, 42)
    assert_allclose(y, (x - x.mean())[:n], rtol=0, atol=1e-14)
    for draw in (y, np.random.default_rng(42).normal(0.0, sigma, n)):
        assert np.var(draw) == pytest.approx(sigma**2, rel=4 * np.sqrt(2 / n))


def test_seeded_reproducibility():
    a = noise_from_psd(SPEC, 5000, DT, seed=7)
    assert_array_equal(a, noise_from_psd(SPEC, 5000, DT, seed=7))
    assert_array_equal(a, SPEC.sample(5000, 7))
    b = noise_from_psd(SPEC, 5000, DT, seed=8)
    assert not np.any(a == b)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.2  # independent draws (both 1/f-heavy)
    # a longer record of the same seed is another draw: the FFT length changes
    assert noise_from_psd(SPEC, 9000, DT, seed=7)[:5000].tolist() != a.tolist()


def test_f_min_holds_the_psd_below_it():
    """``psd`` is called once, on the bins k/(m dt), k = 1..m/2 (never 0), each below
    ``f_min_hz`` replaced by ``f_min_hz``; the draw equals the one of the held PSD without
    ``f_min_hz`` (bit for bit)."""
    calls = []

    def recording(f):
        calls.append(f.copy())
        return SPEC(f)

    n, f_min = 3000, 20.0
    y = noise_from_psd(recording, n, DT, seed=3, f_min_hz=f_min)
    m = 4096
    (f,) = calls
    bins = np.arange(1, m // 2 + 1) / (m * DT)
    assert_allclose(f, np.maximum(bins, f_min), rtol=1e-15)
    assert f.min() == f_min and np.sum(f == f_min) == np.sum(bins <= f_min)
    held = noise_from_psd(lambda g: SPEC(np.maximum(g, f_min)), n, DT, seed=3)
    assert_array_equal(y, held)
    assert not np.array_equal(y, noise_from_psd(SPEC, n, DT, seed=3))


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.5, 1.0, 1.0 + 1e-9, 1.5, 2.0])
@pytest.mark.parametrize("band", [(0.1, 1.0), (1.0, 1e4), (1e-3, None)])
def test_rms_against_numerical_integration(alpha, band):
    """The analytic band RMS against scipy's quad of the PSD (in ln f, where 1/f is smooth),
    to 1e-10 (quad's tolerance); alpha near 1 takes the expm1 branch."""
    spec = NoiseSpectrum(0.3, dt=DT, flicker_corner_hz=5.0, alpha=alpha)
    lo, hi = band[0], spec.nyquist_hz if band[1] is None else band[1]
    power = quad(lambda t: float(spec(np.exp(t))) * np.exp(t), np.log(lo), np.log(hi),
                 epsabs=0, epsrel=1e-12, limit=200)[0]
    assert spec.rms(*band) == pytest.approx(np.sqrt(power), rel=1e-10)
    # the band splits: power in [lo, 1 Hz] + [1 Hz, hi] is the power in [lo, hi]
    if lo < 1.0 < hi:
        parts = spec.rms(lo, 1.0) ** 2 + spec.rms(1.0, hi) ** 2
        assert parts == pytest.approx(spec.rms(lo, hi) ** 2, rel=1e-12)


def test_rms_from_zero():
    """From 0 the white part alone is white_std over the whole band; with alpha < 1 the flicker
    part converges at 0 (f_c^alpha f_hi^(1-alpha)/(1-alpha))."""
    assert NoiseSpectrum(0.7, dt=DT).rms(0.0) == pytest.approx(0.7, rel=1e-14)
    spec = NoiseSpectrum(0.7, dt=DT, flicker_corner_hz=2.0, alpha=0.5)
    power = spec.white_psd * (100.0 + 2.0**0.5 * 100.0**0.5 / 0.5)
    assert spec.rms(0.0, 100.0) ** 2 == pytest.approx(power, rel=1e-13)


def test_spectrum_values():
    spec = NoiseSpectrum(2.0, dt=1e-3, flicker_corner_hz=10.0, alpha=2.0)
    assert spec.white_psd == pytest.approx(8e-3) and spec.nyquist_hz == 500.0
    assert_allclose(spec([5.0, 10.0, 20.0]), 8e-3 * np.array([5.0, 2.0, 1.25]), rtol=1e-15)
    assert spec(np.ones((2, 3))).shape == (2, 3)
    assert_array_equal(NoiseSpectrum(1.0, dt=1e-3)([0.0, 3.0]), [2e-3, 2e-3])


# -- bad input -------------------------------------------------------------------------------
def _nan_above_100(f):
    return np.where(f > 100.0, np.nan, 1.0)


@pytest.mark.parametrize("call, exc, match", [
    (lambda: noise_from_psd(1.0, 100, DT, seed=0), TypeError, r"psd must be callable"),
    (lambda: noise_from_psd(lambda f: 1.0, 100, DT, seed=0), ValueError,
     r"psd must return one value per frequency, shape \(64,\).*got shape \(\)"),
    (lambda: noise_from_psd(lambda f: "x", 100, DT, seed=0), TypeError,
     r"psd must return real numbers"),
    (lambda: noise_from_psd(_nan_above_100, 1000, 1e-3, seed=0), ValueError,
     r"psd must be finite and >= 0.*got nan at f = 100.5859375 Hz"),
    (lambda: noise_from_psd(lambda f: 1.0 - f / 200.0, 1000, 1e-3, seed=0), ValueError,
     r"got -0.0009765625 at f = 200.1953125 Hz \(308 bad value"),
    (lambda: noise_from_psd(SPEC, 1, DT, seed=0), ValueError, r"n_samples must be an integer >= 2"),
    (lambda: noise_from_psd(SPEC, 10.0, DT, seed=0), ValueError, r"n_samples must be an integer"),
    (lambda: noise_from_psd(SPEC, True, DT, seed=0), ValueError, r"n_samples must be an integer"),
    (lambda: noise_from_psd(SPEC, 10, 0.0, seed=0), ValueError, r"dt must be > 0 \[s\]"),
    (lambda: noise_from_psd(SPEC, 10, np.nan, seed=0), ValueError, r"dt must be finite"),
    (lambda: noise_from_psd(SPEC, 10, DT, seed=1.5), ValueError, r"seed must be an integer >= 0"),
    (lambda: noise_from_psd(SPEC, 10, DT, seed=-1), ValueError, r"seed must be an integer >= 0"),
    (lambda: noise_from_psd(SPEC, 10, DT, seed=None), ValueError, r"seed must be an integer"),
    (lambda: noise_from_psd(SPEC, 10, DT, seed=True), ValueError, r"seed must be an integer"),
    (lambda: noise_from_psd(SPEC, 10, DT, seed=0, f_min_hz=0.0), ValueError,
     r"f_min_hz must be > 0 \[Hz\]"),
    (lambda: noise_from_psd(SPEC, 10, DT, seed=0, f_min_hz=2e4), ValueError,
     r"f_min_hz must be at most the Nyquist frequency"),
    (lambda: NoiseSpectrum(0.0, dt=DT), ValueError, r"white_std must be > 0"),
    (lambda: NoiseSpectrum(1.0, dt=-1.0), ValueError, r"dt must be > 0 \[s\]"),
    (lambda: NoiseSpectrum(1.0, dt=DT, flicker_corner_hz=-1.0), ValueError,
     r"flicker_corner_hz must be >= 0 \[Hz\]; got -1.0"),
    (lambda: NoiseSpectrum(1.0, dt=DT, alpha=0.0), ValueError, r"alpha must be > 0"),
    (lambda: NoiseSpectrum("1", dt=DT), TypeError, r"white_std must be a real number"),
    (lambda: SPEC([1.0, 0.0]), ValueError, r"f_hz must be finite and > 0 \(the flicker part"),
    (lambda: NoiseSpectrum(1.0, dt=DT)([-1.0]), ValueError, r"f_hz must be finite and >= 0"),
    (lambda: SPEC("abc"), TypeError, r"f_hz must be real numbers"),
    (lambda: SPEC.rms(10.0, 1.0), ValueError, r"0 <= f_lo_hz < f_hi_hz.*f_lo_hz=10.0"),
    (lambda: SPEC.rms(-1.0), ValueError, r"0 <= f_lo_hz < f_hi_hz"),
    (lambda: SPEC.rms(0.0), ValueError, r"f_lo_hz must be > 0 where the flicker part"),
    (lambda: SPEC.sample(10, -3), ValueError, r"seed must be an integer >= 0"),
])
@pytest.mark.slow
def test_bad_arguments_are_named(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
