"""resetlab.hysteresis: the Prandtl-Ishlinskii operator against its analytic results.

The reference implementation (``apply``, a per-sample clamp of every play) is checked
against routes that do not share its code: Masing's rule for the major and minor loops
(``major_loop``, from the virgin curve), the closed-form describing functions against the
operator's own output projected on the input's first harmonic (``signals.fourier_coefficient``,
a rectangle rule over a sampled period) and against ``scipy.integrate.quad`` of the Masing
branches, and, for a sine, python-control's backlash describing function play by play.

Triangles are built from integer sample counts (``_triangle``) so that their peaks fall on
samples: a triangle whose peak falls between samples reverses below ``U`` and traces a
smaller loop, which is a property of the sampling, not of the operator.
"""

import dataclasses

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.integrate import quad

from resetlab.hysteresis import MajorLoop, PrandtlIshlinskii
from resetlab.lti import nrc
from resetlab.signals import fourier_coefficient
from resetlab.units import rad_to_deg

U = 0.23  # input amplitude [input units] (about the suite's triangle amplitude over G(0))


def _triangle(quarter: int, periods: float, amplitude: float = U, step: int = 1):
    """A triangle from 0, rising, ``quarter`` samples per quarter period, ``periods`` long;
    its values are ``amplitude * j/quarter`` for integers ``j`` (every ``step``-th of a finer
    grid with the same formula: identical floats)."""
    k = np.arange(int(round(4 * quarter * periods)) + 1) * step
    q = quarter * step
    phase = np.mod(k + q, 4 * q)  # 0 at the trough
    j = np.where(phase <= 2 * q, phase - q, 3 * q - phase)
    return amplitude * j / q


def _general_operator():
    """Thresholds not uniform, some above U, weights of both signs, non-unit gains."""
    rng = np.random.default_rng(20260214)
    r = np.sort(rng.uniform(0.0, 1.3 * U, 12))
    w = rng.normal(0.15, 0.25, 12)
    return PrandtlIshlinskii(r, w, linear_weight=0.8, gain=1.7)


OPERATORS = {
    "uniform 2 %": lambda: PrandtlIshlinskii.uniform(U, 0.02),
    "uniform 15 %, odd n": lambda: PrandtlIshlinskii.uniform(U, 0.15, 9),
    "general": _general_operator,
}


def _branch_reference(op, u, start):
    """Masing's loop at ``u[start:]``: the descending branch where the input arrived falling,
    the ascending one where it arrived rising (the extremes are on both)."""
    loop = op.major_loop(U, u[start:])
    falling = np.diff(u)[start - 1:] < 0
    return np.where(falling, loop.descending, loop.ascending)


# -- the major loop ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(OPERATORS))
def test_operator_traces_masings_major_loop(name):
    """From the first reversal on, the steady periodic response is Masing's loop
    y = phi(U) - 2 phi((U - u)/2) falling, -phi(U) + 2 phi((u + U)/2) rising, to rounding:
    1e-12 of the peak-to-peak (the two compute the same sums in different orders)."""
    op = OPERATORS[name]()
    u = _triangle(250, 3.0)
    y = op.apply(u)
    start = 250  # the first peak: from here the loop is periodic
    ref = _branch_reference(op, u, start)
    ptp = np.ptp(y[start:])
    assert np.max(np.abs(y[start:] - ref)) <= 1e-12 * ptp
    # and the quarter before the peak is the virgin curve
    assert_allclose(y[:start + 1], op.virgin(u[:start + 1]), rtol=0, atol=1e-15 * ptp)


@pytest.mark.parametrize("h", [0.02, 0.05, 0.15])
def test_uniform_width_ratio_is_the_requested_one(h):
    """The width ratio of ``uniform(U, h)`` at U is h, analytically (exact to rounding) and
    measured on the simulated loop: the largest gap between the branches' samples at the same
    inputs (u = 0 is a sample, where the gap is largest) over the output's peak-to-peak."""
    op = PrandtlIshlinskii.uniform(U, h)
    assert op.width_ratio(U) == pytest.approx(h, rel=1e-12)
    q = 200
    u = _triangle(q, 2.0)
    y = op.apply(u)
    falling, rising = slice(q, 3 * q + 1), slice(3 * q, 5 * q + 1)  # U -> -U, -U -> U
    gap = y[falling][::-1] - y[rising]  # both at u = -U ... U
    assert_array_equal(u[falling][::-1], u[rising])
    measured = np.max(np.abs(gap)) / np.ptp(y[q:])
    assert measured == pytest.approx(h, rel=1e-12)
    # Rayleigh-type: at half the amplitude the gap is a quarter (~ U^2), the peak-to-peak a
    # bit more than half (its play part grows faster than U): the ratio a bit above h/2
    assert 0.5 * h < op.width_ratio(U / 2) < 0.6 * h


def test_loop_closes_exactly():
    """After the first reversal the output is periodic to the last bit: every clamp sees the
    same values again, so every play returns to the same state."""
    op = _general_operator()
    q = 100
    u = _triangle(q, 4.0)
    y = op.apply(u)
    period = 4 * q
    assert_array_equal(y[q + period:], y[q:-period])
    assert y[q + period] == y[q]  # the peak's output, one period on


# -- rate independence -------------------------------------------------------------------------
@pytest.mark.slow
def test_rate_independent_triangles_at_1_and_300_hz():
    """Triangles at 1.002 Hz and 297.6 Hz sampled at 30 us (33,264 and 112 samples per period,
    so that the peaks fall on samples) trace the same curve: the fast run's samples are a
    subset of the slow run's input values, and the outputs there are equal bit for bit (on a
    monotone stretch ``max(max(p, a - r), b - r) = max(p, b - r)`` holds in floating point)."""
    dt = 30e-6
    fast_q, ratio = 28, 297  # 4 x 28 = 112 samples; the slow triangle is 297 times slower
    fast = _triangle(fast_q, 2.0, step=ratio)
    slow = _triangle(fast_q * ratio, 2.0)
    assert 1 / (4 * fast_q * dt) == pytest.approx(297.62, abs=0.01)
    assert 1 / (4 * fast_q * ratio * dt) == pytest.approx(1.00208, abs=1e-5)
    op = PrandtlIshlinskii.uniform(U, 0.0274)
    y_fast, y_slow = op.apply(fast), op.apply(slow)
    assert_array_equal(slow[::ratio], fast)
    assert_array_equal(y_slow[::ratio], y_fast)
    # and both are the major loop, from the first peak
    ref = _branch_reference(op, slow, fast_q * ratio)
    assert np.max(np.abs(y_slow[fast_q * ratio:] - ref)) <= 1e-12 * np.ptp(y_slow)


# -- minor loops and wiping out ----------------------------------------------------------------
def _path(*points, step=U / 400):
    """Piecewise-linear input through ``points``, about ``step`` per sample, every corner a
    sample (exactly); returns the input and the corners' indices."""
    out, corners = [np.array([points[0]])], [0]
    for a, b in zip(points[:-1], points[1:], strict=True):
        n = max(1, int(round(abs(b - a) / step)))
        seg = a + (b - a) * np.arange(1, n + 1) / n
        seg[-1] = b
        out.append(seg)
        corners.append(corners[-1] + n)
    return np.concatenate(out), corners


def test_minor_loop_closes_and_the_outer_branch_resumes():
    """0 -> U -> -U -> u1 -> u2 -> u1 -> U: the minor loop u1 -> u2 -> u1 returns to the
    output it left at u1 (exactly: return-point memory), its descending branch is Masing's
    y1 - 2 phi((u1 - u)/2) (congruent minor loops), and past u1 the output is the major loop's
    ascending branch, as if the minor loop had not happened (wiping out): equal bit for bit
    to the run without it."""
    op = _general_operator()
    u1, u2 = 0.4 * U, -0.3 * U
    with_minor, (_, _, _, i1, i2, i3, _) = _path(0.0, U, -U, u1, u2, u1, U)
    without, (_, _, _, j1, _) = _path(0.0, U, -U, u1, U)
    assert i1 == j1 and with_minor[i1] == with_minor[i3] == u1 and with_minor[i2] == u2
    y = op.apply(with_minor)
    y0 = op.apply(without)
    assert y[i3] == y[i1]
    down = with_minor[i1:i2 + 1]
    masing = y[i1] - 2 * op.virgin((u1 - down) / 2)
    assert np.max(np.abs(y[i1:i2 + 1] - masing)) <= 1e-12 * np.ptp(y)
    assert np.ptp(y[i1:i2 + 1]) > 0.2 * np.ptp(y)  # a real minor loop, not a sliver
    tail = y[i3:]
    assert_array_equal(with_minor[i3:], without[i1:])
    assert_array_equal(tail, y0[i1:])
    loop = op.major_loop(U, with_minor[i3:])
    assert np.max(np.abs(tail - loop.ascending)) <= 1e-12 * np.ptp(y)


# -- the describing function -------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("h", [0.02, 0.05, 0.15])
def test_normalised_inphase_gain_is_one(h):
    """``uniform(U, h)`` has in-phase first-harmonic gain 1 for a triangle of amplitude U:
    analytically (to rounding), and by projecting the operator's own steady output on the
    triangle's first harmonic (rectangle rule over 2^15 samples of a period: the output has
    kinks, so the rule's error is O(1/N^2), about 1e-9; tolerance 1e-8)."""
    op = PrandtlIshlinskii.uniform(U, h)
    assert op.inphase_gain(U) == pytest.approx(1.0, abs=1e-13)
    q = 1 << 13
    u = _triangle(q, 2.25)
    y = op.apply(u)
    win = slice(q, q + 4 * q)  # one steady period, from the peak
    t = np.arange(4 * q) / (4 * q)  # [periods]
    n1 = (fourier_coefficient(y[win], t, 2 * np.pi)
          / fourier_coefficient(u[win], t, 2 * np.pi))
    assert n1.real == pytest.approx(1.0, abs=1e-8)
    assert n1.imag == pytest.approx(op.first_harmonic(U).imag, abs=1e-8)
    # the thresholds are symmetric about U/2: a sine's in-phase gain is 1 as well, and so is
    # the projection on the triangle itself (the study's normalisation), to the rule's error
    assert op.inphase_gain(U, "sine") == pytest.approx(1.0, abs=1e-13)
    assert np.dot(y[win], u[win]) / np.dot(u[win], u[win]) == pytest.approx(1.0, abs=1e-8)


def _quad_first_harmonic(op, amplitude, waveform):
    """N from quad over the descending half period of Masing's loop (the loop is odd:
    the other half adds the same), with breakpoints at the branch's kinks."""
    def u_of(theta):  # theta in [pi/2, 3 pi/2]: from the peak down to the trough
        if waveform == "triangle":
            return amplitude * (1.0 - 2.0 * (theta - np.pi / 2) / np.pi)
        return amplitude * np.sin(theta)

    r = op.thresholds[op.thresholds < amplitude]
    # the descending branch is linear in u between its kinks u = U - 2 r_i: interpolating
    # it between them is exact
    knots = np.unique(np.r_[-amplitude, amplitude - 2.0 * r, amplitude])
    y_knots = op.major_loop(amplitude, knots).descending

    def y_of(theta):
        return np.interp(u_of(theta), knots, y_knots)

    if waveform == "triangle":
        kinks = np.pi / 2 + np.pi * r / amplitude
    else:
        kinks = np.pi - np.arcsin(np.clip(1.0 - 2.0 * r / amplitude, -1.0, 1.0))
    kw = dict(points=list(kinks), limit=400, epsabs=1e-13 * amplitude, epsrel=1e-11)
    lo, hi = np.pi / 2, 3 * np.pi / 2
    a = quad(lambda th: y_of(th) * np.sin(th), lo, hi, **kw)[0]
    b = quad(lambda th: y_of(th) * np.cos(th), lo, hi, **kw)[0]
    u1 = quad(lambda th: u_of(th) * np.sin(th), lo, hi, **kw)[0]
    return complex(a, b) / u1


@pytest.mark.slow
@pytest.mark.parametrize("waveform", ["triangle", "sine"])
@pytest.mark.parametrize("name", list(OPERATORS))
def test_first_harmonic_against_independent_routes(name, waveform):
    """The closed-form describing function against (1) quad of the Masing branches, with
    breakpoints at every kink (1e-11 of |N|: quad's requested tolerance; it reaches 1e-15)
    and (2) the operator's own output on a sampled steady period projected on sin/cos (1e-8
    of |N|: the rectangle rule on 2^16 samples of an output with kinks, O(1/N^2); it reaches
    1e-10). For a sine, also (3) python-control's backlash describing function, play by play
    (a backlash of width b = 2 r is a play of threshold r), to rounding."""
    op = OPERATORS[name]()
    n_ref = op.first_harmonic(U, waveform)
    assert abs(_quad_first_harmonic(op, U, waveform) - n_ref) <= 1e-11 * abs(n_ref)
    m = 1 << 16
    t = np.arange(m) / m  # [periods]
    if waveform == "triangle":
        period = _triangle(m // 4, 1.0)[:m]
    else:
        period = U * np.sin(2 * np.pi * t)
    u = np.concatenate([period, period])  # the first period ends in the steady state
    y = op.apply(u)[m:]
    n_sim = fourier_coefficient(y, t, 2 * np.pi) / fourier_coefficient(u[m:], t, 2 * np.pi)
    assert abs(n_sim - n_ref) <= 1e-8 * abs(n_ref)
    if waveform == "sine":
        plays = [w * ct.friction_backlash_nonlinearity(2 * r).describing_function(U)
                 for r, w in zip(op.thresholds, op.weights, strict=True) if r < U]
        n_ct = op.gain * (op.linear_weight + sum(plays))
        assert abs(n_ct - n_ref) <= 1e-14 * abs(n_ref)


def test_phase_lag_of_the_studys_loop():
    """The 2.74 % loop, normalised: 2.00 deg of lag for a triangle and 1.33 deg for a sine of
    that amplitude (the "about 1.3 deg" of the study is the sine's), at any frequency."""
    op = PrandtlIshlinskii.uniform(U, 0.0274)
    lag_tri = float(rad_to_deg(-np.angle(op.first_harmonic(U))))
    lag_sin = float(rad_to_deg(-np.angle(op.first_harmonic(U, "sine"))))
    assert lag_tri == pytest.approx(2.00, abs=0.005)
    assert lag_sin == pytest.approx(1.33, abs=0.005)


def test_nrc_pole_leaves_the_origin_when_the_actuator_gain_changes():
    """Why ``uniform`` normalises: with an NRC tuned to 1/G(0), the damped plant
    kappa G/(1 + kappa G C_d) has its pole at 0 only for kappa = 1; 2 % more gain puts it in
    the right half-plane, 2 % less in the left (a plant with one mode and a lag)."""
    g0, wn = 0.5, 2 * np.pi * 700.0
    plant = ct.tf([g0 * wn**2], [1.0, 2 * 0.02 * wn, wn**2]) * ct.tf([1.0], [1 / 2e4, 1.0])
    c_d = nrc(1.0 / g0, 2 * wn)

    def slowest(kappa):
        poles = ct.feedback(kappa * plant, c_d).poles()
        return poles[np.argmin(np.abs(poles))]

    assert abs(slowest(1.0)) < 1e-6
    assert slowest(1.02).real > 1.0 and slowest(0.98).real < -1.0


# -- virgin curve, linear case, state --------------------------------------------------------
def test_virgin_curve_is_the_output_on_a_ramp_from_zero():
    """On a non-decreasing input from 0 the plays are max(u - r_i, 0): the same floating-point
    operations in the same order as ``virgin``, so equal bit for bit (a ramp with holds and
    steps of different sizes, beyond the largest threshold)."""
    op = _general_operator()
    ramp = np.sort(np.r_[0.0, np.random.default_rng(3).uniform(0, 1.6 * U, 3000), U, U])
    assert_array_equal(op.apply(ramp), op.virgin(ramp))
    assert op.virgin(np.array(0.0)).shape == ()


def test_no_plays_is_a_linear_gain():
    """No plays: y = gain (linear_weight u); unit weights give the input back bit for bit
    (what lets a simulator with the operator slot reproduce the plain one exactly)."""
    u = np.random.default_rng(5).normal(0.0, 1.0, 500)
    op = PrandtlIshlinskii([], [], linear_weight=0.7, gain=-1.3)
    assert op.n_plays == 0
    assert_array_equal(op.apply(u), -1.3 * (0.7 * u))
    assert_array_equal(PrandtlIshlinskii(np.zeros(0), np.zeros(0)).apply(u), u)
    assert op.first_harmonic(U) == pytest.approx(-1.3 * 0.7)
    lin = PrandtlIshlinskii.uniform(U, 0.0)  # width 0: zero weights, gain 1
    assert np.all(lin.weights == 0) and lin.gain == 1.0
    assert_array_equal(lin.apply(u), u)


def test_initial_state_continues_a_run():
    """A run split anywhere, the state carried over, is the run in one piece (bit for bit);
    starting from the plays' state at the peak (U - r_i) gives Masing's descending branch."""
    op = _general_operator()
    u = _triangle(300, 2.5)
    whole, end = op.apply(u, return_state=True)
    for cut in (1, 299, 300, 777):
        first, state = op.apply(u[:cut], return_state=True)
        assert_array_equal(np.r_[first, op.apply(u[cut:], state)], whole)
        assert_array_equal(op.apply(u[cut:], initial=state, return_state=True)[1], end)
    peak = np.where(op.thresholds < U, U - op.thresholds, 0.0)
    down = np.linspace(U, -U, 501)
    assert np.max(np.abs(op.apply(down, peak) - op.major_loop(U, down).descending)) <= (
        1e-12 * 2 * op.virgin(U))
    assert_array_equal(op.apply(down[:1], peak, return_state=True)[1], peak)


def test_attributes_are_read_only_float64():
    op = PrandtlIshlinskii([0, 1, 2], [1, 2, 3], linear_weight=2, gain=3)
    for arr in (op.thresholds, op.weights):
        assert arr.dtype == np.float64 and arr.flags.c_contiguous and not arr.flags.writeable
    assert isinstance(op.linear_weight, float) and isinstance(op.gain, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        op.gain = 2.0
    with pytest.raises(ValueError, match="read-only"):
        op.weights[0] = 5.0
    loop = op.major_loop(1.0, [0.0])
    assert isinstance(loop, MajorLoop) and not loop.ascending.flags.writeable


# -- limits of uniform -------------------------------------------------------------------------
@pytest.mark.parametrize("n, limit", [(64, 0.5), (9, 0.5 + 1 / 162), (1, 1.0)])
def test_uniform_refuses_the_infeasible_width_naming_the_limit(n, limit):
    """The largest width ratio of n uniform plays is W/R (infinite play weights): 1/2 for an
    even n, 1/2 + 1/(2 n^2) for an odd one; just below it is feasible."""
    with pytest.raises(ValueError, match=rf"width_ratio must be in \[0, {limit:.6g}\)"):
        PrandtlIshlinskii.uniform(U, limit, n)
    near = PrandtlIshlinskii.uniform(U, limit * (1 - 1e-6), n)
    assert near.width_ratio(U) == pytest.approx(limit * (1 - 1e-6), rel=1e-9)


# -- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize("args, kwargs, exc, match", [
    (([0.0, -1.0], [1.0, 1.0]), {}, ValueError, r"strictly increasing; got thresholds\[1\]"),
    (([-0.1, 1.0], [1.0, 1.0]), {}, ValueError, r"thresholds must be >= 0.*thresholds\[0\] = -0.1"),
    (([0.0, 0.5, 0.5], [1.0, 1.0, 1.0]), {}, ValueError, r"thresholds\[2\] = 0.5 after"),
    (([0.0, np.nan], [1.0, 1.0]), {}, ValueError, r"thresholds must be finite.*thresholds\[1\]"),
    (([0.0, 1.0], [1.0, np.inf]), {}, ValueError, r"weights must be finite.*weights\[1\] = inf"),
    (([0.0, 1.0], [1.0]), {}, ValueError, r"one value per threshold \(2\); got 1"),
    (([[0.0, 1.0]], [1.0, 1.0]), {}, ValueError, r"thresholds must be 1-D; got shape \(1, 2\)"),
    (("abc", [1.0]), {}, TypeError, r"thresholds must be real numbers"),
    (([0.0], [1.0]), {"gain": 0.0}, ValueError, r"gain must be non-zero"),
    (([0.0], [1.0]), {"gain": np.nan}, ValueError, r"gain must be finite"),
    (([0.0], [1.0]), {"linear_weight": np.inf}, ValueError, r"linear_weight must be finite"),
    (([0.0], [1.0]), {"linear_weight": "1"}, TypeError, r"linear_weight must be a real number"),
])
def test_bad_construction_is_named(args, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        PrandtlIshlinskii(*args, **kwargs)


OP = PrandtlIshlinskii([0.0, 0.1], [0.5, 0.5])


@pytest.mark.parametrize("call, exc, match", [
    (lambda: OP.apply([]), ValueError, r"u must hold at least one sample"),
    (lambda: OP.apply([[0.0, 1.0]]), ValueError, r"u must be 1-D"),
    (lambda: OP.apply([0.0, np.nan]), ValueError, r"u must be finite.*u\[1\] = nan"),
    (lambda: OP.apply([0.0], initial=[0.0]), ValueError,
     r"initial must hold one play state per play, shape \(2,\); got shape \(1,\)"),
    (lambda: OP.apply([0.0], initial=[0.0, np.inf]), ValueError, r"initial must be finite"),
    (lambda: OP.virgin([0.1, -0.2]), ValueError, r"x must be >= 0.*got -0.2"),
    (lambda: OP.virgin([np.nan]), ValueError, r"x must be finite"),
    (lambda: OP.major_loop(0.0, [0.0]), ValueError, r"amplitude must be > 0"),
    (lambda: OP.major_loop(1.0, [1.5]), ValueError, r"u must lie in \[-amplitude, amplitude\]"),
    (lambda: OP.width_ratio(-1.0), ValueError, r"amplitude must be > 0"),
    (lambda: PrandtlIshlinskii([0.5], [1.0], linear_weight=0.0).width_ratio(0.4), ValueError,
     r"no output swing"),
    (lambda: OP.first_harmonic(1.0, "square"), ValueError, r"waveform must be one of"),
    (lambda: OP.inphase_gain(np.inf), ValueError, r"amplitude must be finite"),
    (lambda: PrandtlIshlinskii.uniform(0.0, 0.02), ValueError, r"amplitude must be > 0"),
    (lambda: PrandtlIshlinskii.uniform(U, -0.01), ValueError, r"width_ratio must be in \[0, 0.5\)"),
    (lambda: PrandtlIshlinskii.uniform(U, None), TypeError, r"width_ratio must be a real number"),
    (lambda: PrandtlIshlinskii.uniform(U, 0.02, 0), ValueError, r"n_plays must be an integer >= 1"),
    (lambda: PrandtlIshlinskii.uniform(U, 0.02, 6.0), ValueError, r"n_plays must be an integer"),
])
def test_bad_arguments_are_named(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
