"""resetlab.reliability: sigma_t and sigma_d against routes that do not share its code.

Three independent routes: the exact zero crossings and extrema of a trigger with a known
third harmonic (scipy's brentq and minimize_scalar on the continuous q(theta)); a plain
numpy reading of the sampled definitions (numpy.argmax, numpy.gradient), one frequency at
a time; and resetlab.signals.count_sign_changes for the crossings per period.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.optimize import brentq, minimize_scalar

from resetlab.reliability import TriggerReliability, trigger_reliability
from resetlab.signals import count_sign_changes

N = 1024
SAMPLE = 2.0 / N  # one sample, as a fraction of half a period: sigma_t's resolution
H = 2 * np.pi / N  # one sample [rad]


# -- independent routes ---------------------------------------------------------------------------
def _q(c, orders):
    """The continuous trigger theta -> sum_n |c_n| sin(n theta + angle c_n), vectorised."""
    return lambda th: sum(abs(cn) * np.sin(n * np.asarray(th) + np.angle(cn))
                          for cn, n in zip(c, orders, strict=True))


def _dq(c, orders, order=1):
    """Its ``order``-th derivative (d^k/dtheta^k of sin is sin shifted by k pi/2)."""
    return lambda th: sum(abs(cn) * n**order * np.sin(n * np.asarray(th) + np.angle(cn)
                                                      + order * np.pi / 2)
                          for cn, n in zip(c, orders, strict=True))


def _roots(f, lo, hi, points=20001):
    """Every zero of f in (lo, hi), bracketed on a dense grid and refined by brentq."""
    x = np.linspace(lo, hi, points)
    y = f(x)
    idx = np.flatnonzero(y[:-1] * y[1:] < 0)
    return np.array([brentq(f, x[i], x[i + 1], xtol=1e-14) for i in idx])


def _window(c1):
    """The half period (theta_lo, theta_hi) of q1 between its sampled max and min, by index."""
    q1 = abs(c1) * np.sin(H * np.arange(N) + np.angle(c1))
    lo, hi = sorted((int(np.argmax(q1)), int(np.argmin(q1))))
    return lo * H, hi * H


def _reference(c, orders, n=N):
    """The sampled definitions read literally, in numpy: (sigma_t, sigma_d)."""
    theta = 2 * np.pi * np.arange(n) / n
    q = _q(c, orders)(theta)
    q1 = _q(c[:1], orders[:1])(theta)
    if not np.any(q1):
        return np.nan, np.nan
    lo, hi = sorted((int(np.argmax(q1)), int(np.argmin(q1))))
    window = np.arange(lo + 1, hi)

    def first_of_runs(k):
        return k[np.r_[True, np.diff(k) > 1]] if k.size else k

    k1 = first_of_runs(window[q1[window] * q1[window - 1] <= 0])
    K = first_of_runs(window[q[window] * q[window - 1] <= 0])
    if not (k1.size and K.size):
        return np.nan, np.nan
    a, b = min(k1[0], K.min()), max(k1[0], K.max())
    sigma_t = (b - a) / (n / 2)
    dq = np.gradient(q)
    ddq, dq1 = np.gradient(dq), np.gradient(q1)

    def stationary(s0, s1):
        k = np.arange(max(s0, 1), min(s1, n - 2) + 1)
        return first_of_runs(k[dq[k] * dq[k - 1] <= 0])

    big = np.max(np.abs(q))
    if K.size == 1:
        s = stationary(*sorted((int(np.argmax(q)), int(np.argmin(q)))))
        s = s[q[s] * ddq[s] > 0]
        return sigma_t, (1 - np.min(np.abs(q[s])) / big) if s.size else 0.0
    s = stationary(a, b)
    s = s[(q[s] * ddq[s] < 0) & (dq1[s] * ddq[s] > 0)]
    return sigma_t, (1 + np.max(np.abs(q[s])) / big) if s.size else np.nan


def _third(a, psi, phi0=0.0, c1=1.0):
    """Harmonics of q(theta) = c1 sin(u) + a c1 sin(3u + psi), u = theta + phi0, as (2, 1)."""
    return np.array([[c1 * np.exp(1j * phi0)], [a * c1 * np.exp(1j * (3 * phi0 + psi))]])


# -- (a) a pure sinusoid -------------------------------------------------------------------------
def test_a_pure_sinusoid_resets_where_its_first_harmonic_says(rng):
    c1 = rng.uniform(0.1, 10.0, 40) * np.exp(1j * rng.uniform(-np.pi, np.pi, 40))
    c = np.vstack([c1, np.zeros((2, 40))])  # orders 1, 3, 5 with no 3rd or 5th harmonic
    rel = trigger_reliability(c, [1, 3, 5])
    assert isinstance(rel, TriggerReliability)
    # q = q1 sample for sample, so the crossings coincide: 0 exactly (within a sample is the
    # definition's resolution)
    assert np.all(rel.sigma_t < SAMPLE / 2)
    assert_array_equal(rel.sigma_d, 0.0)  # a sinusoid has no near-crossing
    assert_array_equal(rel.crossings, 2)
    assert rel.defined.all()


# -- (b) a crossing moved by a known angle --------------------------------------------------------
@pytest.mark.parametrize("delta", [0.3, -0.5, 0.05])
@pytest.mark.parametrize("phi0", [0.4, 2.0, 4.5])  # either half of the period is the window
def test_b_sigma_t_is_the_shift_of_the_crossing(delta, phi0):
    a = 0.5
    # q(u) = sin u + a sin(3u + psi) vanishes at u = pi + delta when
    # sin(3 delta + psi) = -sin(delta)/a (sin(pi + x) = -sin x, sin(3 pi + x) = -sin x)
    psi = np.arcsin(-np.sin(delta) / a) - 3 * delta
    c = _third(a, psi, phi0)
    lo, hi = _window(c[0, 0])
    roots = _roots(_q(c[:, 0], [1, 3]), lo, hi)
    nominal = _roots(_q(c[:1, 0], [1]), lo, hi)
    assert roots.size == 1 and nominal.size == 1  # one crossing of each in the window
    assert_allclose(abs(roots[0] - nominal[0]), abs(delta), atol=1e-9)  # brentq's xtol
    rel = trigger_reliability(c, [1, 3])
    # each sampled crossing is the first sample after the exact one: the difference of two
    # is off by less than one sample
    assert abs(rel.sigma_t[0] - abs(delta) / np.pi) < SAMPLE
    assert rel.crossings[0] == 2 and rel.defined[0]


# -- (c) a near-crossing --------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("a, psi", [(0.3, 0.2), (0.5, -0.3), (0.8, 0.1)])
def test_c_sigma_d_of_a_near_crossing(a, psi):
    phi0 = 0.7
    c = _third(a, psi, phi0)
    f, d1, d2 = _q(c[:, 0], [1, 3]), _dq(c[:, 0], [1, 3]), _dq(c[:, 0], [1, 3], 2)
    # q = sin u + a sin(3u + psi) with 1/9 < a < 1 and small psi: positive on (0, pi) in u
    # with two maxima and a local minimum near u = pi/2 (a near-crossing), mirrored below
    assert _roots(f, 0.0, 2 * np.pi, 200001).size == 2  # no extra crossing
    u_min = minimize_scalar(f, bounds=(np.pi / 2 - phi0 - 0.6, np.pi / 2 - phi0 + 0.6),
                            method="bounded", options={"xatol": 1e-12})
    assert d2(u_min.x) > 0 and u_min.fun > 0  # a local minimum above zero
    delta = u_min.fun
    grid = np.linspace(0, 2 * np.pi, 400001)
    peak = np.max(np.abs(f(grid)))  # dense grid: off by < max|q''| (pi/400000)^2/2 ~ 1e-10
    rel = trigger_reliability(c, [1, 3])
    # Tolerance from the sampling: the stationary sample taken is the first one after the
    # exact extremum (within one sample h), so |q| there exceeds Delta by at most
    # max|q''| h^2/2; the sampled peak misses the true one by at most max|q''| (h/2)^2/2.
    # max|q''| <= |c_1| + 9 |c_3| = 1 + 9a.
    curv = (1 + 9 * a) * H**2 / 2
    tol = curv / peak + delta * (curv / 4) / peak**2
    assert abs(rel.sigma_d[0] - (1 - delta / peak)) < tol
    assert rel.crossings[0] == 2 and rel.defined[0]
    assert abs(d1(u_min.x)) < 1e-6  # the minimiser found the stationary point


# -- (d) multiple crossings -----------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("a, psi, phi0", [(2.0, 0.3, 0.25), (3.0, -0.4, 3.7), (1.6, 0.0, 1.1)])
def test_d_multiple_crossings(a, psi, phi0):
    c = _third(a, psi, phi0)
    f, d1, d2 = _q(c[:, 0], [1, 3]), _dq(c[:, 0], [1, 3]), _dq(c[:, 0], [1, 3], 2)
    q1d = _dq(c[:1, 0], [1])
    assert _roots(f, 0.0, 2 * np.pi, 200001).size == 6  # a large third harmonic: six
    lo, hi = _window(c[0, 0])
    roots = _roots(f, lo, hi)
    nominal = _roots(_q(c[:1, 0], [1]), lo, hi)[0]
    assert roots.size == 3
    span = (max(nominal, roots.max()) - min(nominal, roots.min())) / np.pi
    # the bumps the definition takes: stationary points between min(k1, K) and max(k1, K)
    # with q q'' < 0 (pointing away from zero) and q1' q'' > 0, found from the roots of q'
    a_, b_ = min(nominal, roots.min()), max(nominal, roots.max())
    stat = _roots(d1, a_, b_)
    bumps = stat[(f(stat) * d2(stat) < 0) & (q1d(stat) * d2(stat) > 0)]
    assert bumps.size >= 1
    delta = np.max(np.abs(f(bumps)))
    peak = np.max(np.abs(f(np.linspace(0, 2 * np.pi, 400001))))
    rel = trigger_reliability(c, [1, 3])
    assert rel.crossings[0] == 6
    assert abs(rel.sigma_t[0] - span) < SAMPLE  # two sampled ends, each within one sample
    assert rel.sigma_d[0] > 1  # multiple resets
    curv = (1 + 9 * a) * H**2 / 2  # as in (c): max|q''| <= 1 + 9a, one sample off
    assert abs(rel.sigma_d[0] - (1 + delta / peak)) < curv / peak + delta * (curv / 4) / peak**2


def test_an_undefined_sigma_d_is_nan_and_only_there():
    # six crossings per period with one of them inside the last sample pair of q1's half
    # period (q1 = sin theta: its minimum is sample 3N/4): the window keeps two crossings
    # of q, with the bump between them pointing away from zero against q1's slope,
    # so no stationary point qualifies and sigma_d is undefined; sigma_t is not.
    a = 2.0
    theta_r = 1.5 * np.pi - H / 2
    psi = np.pi - np.arcsin(-np.sin(theta_r) / a) - 3 * theta_r
    c = _third(a, psi)
    rel = trigger_reliability(c, [1, 3])
    t_ref, d_ref = _reference(c[:, 0], [1, 3])
    assert np.isnan(d_ref) and np.isnan(rel.sigma_d[0]) and not rel.defined[0]
    assert np.isfinite(rel.sigma_t[0]) and rel.sigma_t[0] == t_ref


def test_a_zero_first_harmonic_leaves_both_undefined():
    c = np.array([[0.0, 1.0], [0.3, 0.3]])
    rel = trigger_reliability(c, [1, 3])
    assert np.isnan(rel.sigma_t[0]) and np.isnan(rel.sigma_d[0]) and not rel.defined[0]
    assert rel.defined[1] and rel.crossings.tolist() == [6, 2]


# -- the sampled definitions read literally -------------------------------------------------------
@pytest.mark.slow
def test_the_kernel_is_the_definition(rng):
    m = 300
    orders = np.array([1, 3, 5, 7])
    scale = np.array([1.0, 1.5, 0.6, 0.3])[:, None] * rng.uniform(0, 1, (4, m))
    c = scale * np.exp(1j * rng.uniform(-np.pi, np.pi, (4, m)))
    rel = trigger_reliability(c, orders)
    ref = np.array([_reference(c[:, i], orders) for i in range(m)])
    # q is summed in another order here (|c| sin(n theta + angle c) vs Re c sin + Im c cos):
    # rounding, which moves no crossing or stationary sample on these random triggers
    assert_array_equal(rel.sigma_t, ref[:, 0])
    assert_allclose(rel.sigma_d, ref[:, 1], rtol=0, atol=1e-12)
    assert_array_equal(rel.defined, np.isfinite(ref[:, 1]))
    assert set(np.unique(rel.crossings)) > {2}  # the sample holds multiple-reset cases too
    assert np.any(rel.sigma_d[rel.crossings == 2] > 0)  # and near-crossings


# -- (e) crossings per period ---------------------------------------------------------------------
def test_e_crossings_are_counted_as_signals_counts_them(rng):
    m = 200
    orders = [1, 3, 5]
    c = (rng.uniform(0, 1, (3, m)) * np.array([[1.0], [2.0], [1.0]])
         * np.exp(1j * rng.uniform(-np.pi, np.pi, (3, m))))
    rel = trigger_reliability(c, orders, samples_per_period=512)
    theta = 2 * np.pi * np.arange(512) / 512
    want = [count_sign_changes(_q(c[:, i], orders)(theta), periodic=True) for i in range(m)]
    assert_array_equal(rel.crossings, want)
    assert rel.crossings.dtype.kind == "i"


def test_results_are_read_only():
    rel = trigger_reliability(np.array([[1.0 + 0.5j], [0.2]]), [1, 3])
    for arr in (rel.sigma_t, rel.sigma_d, rel.defined, rel.crossings):
        assert arr.shape == (1,) and not arr.flags.writeable


# -- (f) bad input --------------------------------------------------------------------------------
GOOD = np.ones((2, 3), dtype=complex)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(orders=[3, 5]), ValueError, r"orders must be odd, increasing and start at 1.*\[3, 5\]"),
    (dict(orders=[1, 2]), ValueError, r"orders must be odd.*\[1, 2\]"),
    (dict(orders=[1, 1]), ValueError, r"orders must be odd, increasing"),
    (dict(orders=[1.0, 3.0]), ValueError, r"orders must be a non-empty 1-D array of integers"),
    (dict(orders=[]), ValueError, r"orders must be a non-empty"),
    (dict(orders="13"), ValueError, r"orders must be a non-empty"),
    (dict(samples_per_period=11), ValueError, r"samples_per_period must be an integer >= 12"),
    (dict(samples_per_period=1024.0), ValueError, r"samples_per_period must be an integer"),
    (dict(samples_per_period=True), ValueError, r"samples_per_period must be an integer"),
    (dict(c_q=np.ones((3, 3))), ValueError, r"c_q must have shape.*\(2, m\).*got shape \(3, 3\)"),
    (dict(c_q=np.ones(2)), ValueError, r"c_q must have shape.*got shape \(2,\)"),
    (dict(c_q=np.ones((2, 0))), ValueError, r"c_q must have shape.*m >= 1"),
    (dict(c_q=[[1.0, np.nan], [0.0, 0.0]]), ValueError, r"c_q must be finite; got .*nan"),
    (dict(c_q=[["a"], ["b"]]), TypeError, r"c_q must be complex harmonics"),
    (dict(c_q=None), TypeError, r"c_q must be complex harmonics; got None"),
])
def test_f_bad_input_names_the_argument(kwargs, exc, match):
    args = dict(c_q=GOOD, orders=[1, 3], samples_per_period=64) | kwargs
    with pytest.raises(exc, match=match):
        trigger_reliability(**args)
