"""Numbers that are not what they seem: refused at the public edges, or computed right.

- Complex, text, bytes, boolean and object arrays where real numbers are meant (frequency
  grids, references, amplitudes, measured frequencies and responses): a ``TypeError`` that
  names the argument and its dtype, from the shared validators of ``resetlab._validate``
  (``np.asarray(x, dtype=float)`` would parse ``'1.0'``, read ``True`` as 1 and drop an
  imaginary part with only a ``ComplexWarning``).
- Finite values so large (or small) that a computation overflows: refused where they enter
  (frequencies outside 1e-12..1e12 rad/s, sample counts beyond 2**53, integers too large for
  a float), or computed without overflow (``signals.rms`` of 1e200-sized samples).
- Seeds checked on every call, with noise or without.
- The reset stability test refuses a single frequency, and (given the base-linear open loop)
  a grid that does not span the loop's crossover, saying what the grid must reach.

The table ``CASES`` has the format of ``tests/test_bad_input.py``: (id, call, exception type,
pattern the message must match). The property-based tests draw malformed arrays for four
public functions and require a clear ``TypeError``/``ValueError`` naming the argument, or a
correct finite result: never a NaN, never another exception.
"""

from __future__ import annotations

import decimal
import math

import control as ct
import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import resetlab as rl
from resetlab import _validate, margins, signals
from resetlab.stability import reset_stability
from resetlab.units import hz_to_rad

DT = 30e-6


def _loop(**kw):
    """The mass-spring-damper loop of tests/test_bad_input.py (crossover near 1430 rad/s)."""
    args = dict(plant=ct.tf([1e6], [1.0, 200.0, 1e6]), damping=None,
                tracking=rl.pi_controller(1.0, hz_to_rad(10.0)),
                reset=rl.pfore(100.0, 1.0, 0.0))
    args.update(kw)
    return rl.DualLoop(**args)


LOOP = _loop()


def _verdict(f_lo_hz: float, f_hi_hz: float, gain=None):
    """reset_stability of LOOP on f_lo..f_hi Hz with its base-linear open loop (or ``gain``)."""
    w = hz_to_rad(np.geomspace(f_lo_hz, f_hi_hz, 60))
    return reset_stability(w, LOOP.theta_n(w), True,
                           loop_gain=LOOP.base_linear_open_loop(w) if gain is None else gain)


W3 = np.array([1.0, 10.0, 100.0])
TH3 = np.array([0.5, 1.0, 2.0])

CASES = [
    # -- complex, text, bytes, booleans and objects where real numbers are meant -------------
    ("hosidf complex omega (zero imaginary part)",
     lambda: rl.hosidf(rl.clegg(), np.array([1.0 + 0j, 2.0 + 0j])), TypeError,
     r"omega must be real numbers \[rad/s\]; got .* of dtype complex128 \(complex numbers; "
     r"the imaginary part would be lost"),
    ("hosidf numeric strings", lambda: rl.hosidf(rl.clegg(), ["1", "2"]), TypeError,
     r"omega must be real numbers \[rad/s\]; got \['1', '2'\] of dtype <U1 \(text; not parsed"),
    ("hosidf one numeric string", lambda: rl.hosidf(rl.clegg(), "1.0"), TypeError,
     r"omega must be real numbers .*'1\.0' of dtype <U3"),
    ("hosidf bytes", lambda: rl.hosidf(rl.clegg(), b"1"), TypeError,
     r"omega must be real numbers .* of dtype \|S1 \(bytes"),
    ("hosidf booleans", lambda: rl.hosidf(rl.clegg(), [True, True]), TypeError,
     r"omega must be real numbers .* of dtype bool \(booleans"),
    ("hosidf object array", lambda: rl.hosidf(rl.clegg(), np.array([1.0, 2.0], dtype=object)),
     TypeError, r"omega must be real numbers .* of dtype object \(Python objects"),
    ("open_loop complex omega", lambda: LOOP.open_loop(np.array([100.0 + 0j])), TypeError,
     r"omega must be real numbers \[rad/s\].*complex128"),
    ("margins text grid", lambda: LOOP.margins(["10", "100", "1000"]), TypeError,
     r"omega must be real numbers.*<U4"),
    ("sine amplitude complex 0-d array",
     lambda: rl.sine_reference(10.0, np.array(1.0 + 0j), 0.1, 1e-3), TypeError,
     r"amplitude must be a real number; got .* of dtype complex128"),
    ("sine amplitude boolean 0-d array",
     lambda: rl.sine_reference(10.0, np.array(True), 0.1, 1e-3), TypeError,
     r"amplitude must be a real number; got .* of dtype bool"),
    ("triangle amplitude text array",
     lambda: rl.triangle_reference(10.0, np.array("1.0"), 0.1, 1e-3), TypeError,
     r"amplitude must be a real number; got .* of dtype <U3"),
    ("simulate complex reference",
     lambda: rl.simulate(LOOP, np.zeros(10, dtype=complex), DT), TypeError,
     r"reference must be an array of real numbers; got .* of dtype complex128"),
    ("simulate text reference", lambda: rl.simulate(LOOP, ["0", "1", "0"], DT), TypeError,
     r"reference must be an array of real numbers; got .* of dtype <U1"),
    ("simulate boolean reference", lambda: rl.simulate(LOOP, [True, False, True], DT),
     TypeError, r"reference must be an array of real numbers; got .* of dtype bool"),
    ("as_frd complex frequencies",
     lambda: rl.as_frd(np.array([1.0 + 0j, 2.0 + 0j]), [1.0, 0.5]), TypeError,
     r"omega must be real numbers \[rad/s\]; got .* of dtype complex128"),
    ("as_frd text frequencies", lambda: rl.as_frd(["1", "2"], [1.0, 0.5]), TypeError,
     r"omega must be real numbers \[rad/s\]; got .* of dtype <U1"),
    ("as_frd boolean response", lambda: rl.as_frd([1.0, 2.0], [True, True]), TypeError,
     r"response must be complex numbers; got .* of dtype bool"),
    ("as_frd object response", lambda: rl.as_frd([1.0, 2.0], [1.0, None]), TypeError,
     r"response must be complex numbers; got \[1\.0, None\] of dtype object"),
    ("rms numeric strings", lambda: signals.rms(["1", "2"]), TypeError,
     r"x must be an array of real numbers; got \['1', '2'\] of dtype <U1"),
    ("rms booleans", lambda: signals.rms([True, False]), TypeError,
     r"x must be an array of real numbers; got .* of dtype bool"),
    ("log_share text mask", lambda: signals.log_share(["no", "no"], [1.0, 10.0]), TypeError,
     r"mask must be booleans .* of dtype <U2"),
    ("fit_rational text response", lambda: rl.fit_rational([1.0, 2.0, 3.0], ["1", "2", "3"]),
     TypeError, r"response must be complex numbers; got .* of dtype <U1"),
    ("loop_margins text L", lambda: margins.loop_margins([1.0, 2.0, 3.0], ["2", "1", "0.5"]),
     TypeError, r"L must be complex numbers \(a response on omega\); got .* of dtype <U"),
    ("notch centre as a text array", lambda: rl.notch(np.array("100"), 1.0, 1.0), TypeError,
     r"omega_n must be a real number; got .* of dtype <U3"),
    ("fractional_lead_lag text corner",
     lambda: rl.lti.fractional_lead_lag("10", 100.0, 0.5), TypeError,
     r"omega_L must be a real number; got '10'"),
    ("reset_stability complex omega",
     lambda: reset_stability(W3 + 0j, TH3), TypeError, r"omega must be real numbers.*complex"),
    # -- values that overflow: refused where they enter, or computed without overflow ------
    ("hosidf omega 1e300", lambda: rl.hosidf(rl.clegg(), [1.0, 1e300]), ValueError,
     r"omega must be in \[1e-12, 1e12\] rad/s .*; got 1e\+300 \(1 value\(s\) of 2 outside\)"),
    ("open_loop omega 1e-300", lambda: LOOP.open_loop([1e-300]), ValueError,
     r"omega must be in \[1e-12, 1e12\] rad/s .*over- or underflow.*got 1e-300"),
    ("hosidf integer too large for a float", lambda: rl.hosidf(rl.clegg(), [10**400]),
     TypeError, r"omega must be real numbers .* of dtype object .*integers too large"),
    ("pi_controller gain 10**400", lambda: rl.pi_controller(10**400, 1.0), ValueError,
     r"k_p must be finite; got .* \(too large for a float\)"),
    ("sine duration/dt overflows", lambda: rl.sine_reference(10.0, 1.0, 1e300, 1e-300),
     ValueError, r"the samples in duration/dt = 1e\+300/1e-300 must be finite and at most "
                 r"2\*\*53; got inf"),
    ("coherent window too long", lambda: signals.coherent_window([1e-12], [1], 1e-300),
     ValueError, r"the samples of a window must be finite and at most 2\*\*53"),
    ("whole_periods min_time too long", lambda: signals.whole_periods(1.0, 1, 1e300),
     ValueError, r"the periods in min_time = 1e\+300 s .* must be finite and at most 2\*\*53"),
    ("steady_window settle too long",
     lambda: signals.steady_window(1000, 1e-3, 10.0, settle_periods=1e300), ValueError,
     r"the samples in settle_periods=1e\+300 must be finite and at most 2\*\*53"),
    ("measure transient too long",
     lambda: rl.measure_responses(LOOP, [100.0], dt=DT, settle=1e300), ValueError,
     r"the samples of the transient \(settle=1e\+300 s\) must be finite and at most 2\*\*53"),
    ("fourier phase overflows",
     lambda: signals.fourier_coefficient([1.0, 1.0], [0.0, 1e300], 1e10), ValueError,
     r"n \* omega \* t overflows \(n=1, omega=10000000000\.0 rad/s, max \|t\| = 1e\+300 s\)"),
    ("fourier coefficient beyond a float",
     lambda: signals.fourier_coefficient([1.7e308, 1.7e308], [0.0, 0.0], 1.0), ValueError,
     r"the Fourier coefficient of x \(max \|x\| = 1\.7e\+308\) is too large for a float"),
    ("evaluate at a pole on the axis", lambda: rl.evaluate(ct.tf([1.0], [1.0, 0.0, 1.0]),
                                                           [0.5, 1.0]), ValueError,
     r"sys\(j omega\) is not finite at omega=1\.0 rad/s \(1 of 2 frequencies\)"),
    ("theta_n products overflow",
     lambda: rl.theta_n(np.array([1e200, 1.0]), np.array([1e200, 1.0]), 0.0, 0.0, 1.0),
     ValueError, r"theta_N cannot be computed at index \(0,\) of L: the products of the "
                 r"responses overflow double precision \(\|L\| = 1e\+200"),
    ("notch corner 1e-300", lambda: rl.notch(1e-300, 1.0, 2.0), ValueError,
     r"omega_n must be in \[1e-12, 1e12\] rad/s .*got 1e-300"),
    ("notch Q so small 1/(Q w) overflows", lambda: rl.notch(1e-3, 1e-310, 2.0), ValueError,
     r"notch\(0\.001, 1e-310, 2\.0\) has coefficients beyond double precision"),
    ("lowpass corner 1e200", lambda: rl.lowpass(1e200), ValueError,
     r"omega_lpf must be in \[1e-12, 1e12\] rad/s"),
    ("pi_controller gain times corner overflows", lambda: rl.pi_controller(1e300, 1e10),
     ValueError, r"pi_controller\(1e\+300, 10000000000\.0\) has coefficients beyond double "
                 r"precision"),
    ("max_admissible_gain NaN pm_min",
     lambda: margins.max_admissible_gain(W3, 10.0 / (1j * W3), np.nan, 2.0), ValueError,
     r"pm_min must be finite; got nan"),
    ("max_admissible_gain c_max <= 1",
     lambda: margins.max_admissible_gain(W3, 10.0 / (1j * W3), 0.5, 2.0, c_max=0.5),
     ValueError, r"c_max must be > 1 \(the scan covers \[1/c_max, c_max\]\); got 0\.5"),
    ("max_gain_with_s_peak NaN bound",
     lambda: margins.max_gain_with_s_peak(W3, 10.0 / (1j * W3), 0.5, 2.0, np.nan), ValueError,
     r"s_peak_max must be finite; got nan"),
    # -- the validator ResetLoop.check_stable needs (tol: finite and >= 0) ----------------
    ("tol validator NaN",
     lambda: _validate.positive_scalar(np.nan, "tol", "-", allow_zero=True), ValueError,
     r"tol must be finite; got nan"),
    ("tol validator negative",
     lambda: _validate.positive_scalar(-1e-9, "tol", "-", allow_zero=True), ValueError,
     r"tol must be >= 0 \[-\]; got -1e-09"),
    # -- seeds: checked on every call, with noise or without ----------------------------------
    ("simulate negative seed without noise", lambda: rl.simulate(LOOP, np.zeros(10), DT,
                                                                  seed=-1), ValueError,
     r"seed must be None or an integer >= 0; got -1"),
    ("simulate text seed without noise", lambda: rl.simulate(LOOP, np.zeros(10), DT, seed="1"),
     TypeError, r"seed must be None or an integer >= 0; got '1'"),
    ("simulate float seed without noise", lambda: rl.simulate(LOOP, np.zeros(10), DT,
                                                               seed=1.5), TypeError,
     r"seed must be None or an integer >= 0; got 1\.5"),
    ("simulate bool seed", lambda: rl.simulate(LOOP, np.zeros(10), DT, noise_std=1e-3,
                                               seed=True), TypeError,
     r"seed must be None or an integer >= 0; got True"),
    ("simulate Generator seed", lambda: rl.simulate(LOOP, np.zeros(10), DT, noise_std=1e-3,
                                                    seed=np.random.default_rng(1)), TypeError,
     r"seed must be None or an integer >= 0; got Generator"),
    ("simulate bad seed with noise samples",
     lambda: rl.simulate(LOOP, np.zeros(10), DT, noise=np.zeros(10), seed=-2), ValueError,
     r"seed must be None or an integer >= 0; got -2"),
    ("simulate_many negative seed without noise",
     lambda: rl.simulate_many(LOOP, np.zeros((2, 10)), DT, seed=-5), ValueError,
     r"seed must be None or an integer >= 0; got -5"),
    ("measure_responses negative seed without noise",
     lambda: rl.measure_responses(LOOP, [300.0], dt=DT, seed=-3), ValueError,
     r"seed must be None or an integer >= 0; got -3"),
    ("tracking_rms text seed without noise",
     lambda: rl.tracking_rms(LOOP, 100.0, 1.0, periods=1, settle=0.0, dt=DT, seed="x"),
     TypeError, r"seed must be None or an integer >= 0; got 'x'"),
    # -- verdicts that refuse to guess --------------------------------------------------------
    ("reset_stability one frequency", lambda: LOOP.reset_stability([1000.0]), ValueError,
     r"omega must hold at least 2 frequencies; got .*: the verdict depends on theta_N over "
     r"frequency"),
    ("reset_stability 0.1-10 Hz, crossover above", lambda: _verdict(0.1, 10.0), ValueError,
     r"omega spans 0\.6283-62\.83 rad/s, where \|L_bl\| stays above 1 \(.* at 62\.83 rad/s\): "
     r"it does not reach the loop's crossover, near .* rad/s .*: extend omega up to .* rad/s "
     r"or beyond"),
    ("reset_stability stops short of an octave above the crossover",
     lambda: _verdict(1.0, 300.0), ValueError,
     r"omega spans 6\.283-1885 rad/s, which does not reach an octave beyond the loop's "
     r"crossover near 14\d\d rad/s \(where \|L_bl\| crosses 1\): extend omega up to "
     r"2\.\d+e\+03 rad/s or beyond"),
    ("reset_stability grid above the crossover", lambda: _verdict(500.0, 5000.0), ValueError,
     r"omega spans 3142-3\.142e\+04 rad/s, where \|L_bl\| stays below 1 .* extend omega down "
     r"to .* rad/s or below"),
    ("reset_stability flat gain, no crossover",
     lambda: reset_stability(W3, TH3, loop_gain=np.full(3, 0.5)), ValueError,
     r"stays below 1 \(0\.5 at 1 rad/s\) and does not rise towards low frequency: .* the loop "
     r"may have none"),
    ("reset_stability loop_gain shape",
     lambda: reset_stability(W3, TH3, loop_gain=np.ones(2)), ValueError,
     r"loop_gain must be of the shape of omega, \(3,\); got shape \(2,\)"),
    ("reset_stability loop_gain NaN",
     lambda: reset_stability(W3, TH3, loop_gain=[2.0, np.nan, 0.5]), ValueError,
     r"loop_gain must be finite; got .*nan"),
    ("reset_stability loop_gain zero",
     lambda: reset_stability(W3, TH3, loop_gain=[2.0, 0.0, 0.5]), ValueError,
     r"loop_gain must be non-zero; got 0 at index 1"),
    ("reset_stability loop_gain text",
     lambda: reset_stability(W3, TH3, loop_gain=["2", "1", "0.5"]), TypeError,
     r"loop_gain must be complex or real numbers; got .* of dtype <U3"),
]


@pytest.mark.parametrize("call, exc, pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_clearly(call, exc, pattern, tmp_path):
    with pytest.raises(exc, match=pattern):
        call(tmp_path) if call.__code__.co_argcount else call()


def test_the_table_is_long_enough():
    assert len(CASES) >= 25
    assert len({c[0] for c in CASES}) == len(CASES)  # one row per kind, each named once


# -- what still works, and works right ---------------------------------------------------------
def test_a_spanning_grid_still_gets_its_verdict():
    """The loop's own grid (1 Hz-5 kHz around the crossover near 1430 rad/s): the same
    verdict with ``loop_gain`` as without it, to the bit."""
    w = hz_to_rad(np.geomspace(1.0, 5000.0, 400))
    th = LOOP.theta_n(w)
    with_gain = reset_stability(w, th, True, loop_gain=LOOP.base_linear_open_loop(w))
    without = LOOP.reset_stability(w)
    assert with_gain.certified and without.certified
    assert with_gain.reason == without.reason
    assert np.array_equal(with_gain.theta, without.theta)


@pytest.mark.parametrize("scale", [1e200, 1e300, 1e-200, 1e-310, 1.0])
def test_rms_is_right_for_huge_and_tiny_samples(scale):
    """rms = sqrt(mean(x^2)) exactly as the unscaled formula gives for unit-sized samples,
    times the scale, where ``x^2`` overflows (1e200, 1e300) or underflows (1e-200, 1e-310)."""
    unit = np.array([3.0, -4.0, 0.0, 12.0, -1.5])
    want = math.sqrt(float(np.mean(unit * unit)))  # 6.2048...
    got = signals.rms(unit * scale)
    assert math.isfinite(got)
    tol = 1e-15 if scale >= 1e-300 else 1e-9  # 1e-310 is subnormal: fewer bits in the samples
    assert got == pytest.approx(want * scale, rel=tol)


def test_rms_of_the_largest_floats():
    big = np.finfo(float).max
    assert signals.rms([big, -big, big]) == pytest.approx(big, rel=1e-15)  # one rounding
    assert signals.rms([1e200] * 7) == pytest.approx(1e200, rel=1e-15)
    # bit for bit the plain formula where the squares neither over- nor underflow
    x = np.random.default_rng(5).normal(size=1001)
    assert signals.rms(x) == float(np.sqrt(np.mean(x * x)))


def test_evaluate_keeps_any_shape():
    """python-control evaluates 1-D lists only; evaluate (and so a loop) takes any shape."""
    w = np.array([[1.0, 10.0], [100.0, 1000.0]])
    h = rl.evaluate(rl.lowpass(10.0), w)
    assert h.shape == (2, 2)
    assert np.array_equal(h.reshape(-1), rl.evaluate(rl.lowpass(10.0), w.reshape(-1)))
    assert LOOP.open_loop(w).shape == (2, 2)


def _exact_rms(a: np.ndarray) -> float:
    """sqrt(mean(x^2)) in 60-digit decimal arithmetic, rounded once to a float."""
    with decimal.localcontext() as ctx:
        ctx.prec = 60
        total = sum((decimal.Decimal(float(v)) ** 2 for v in a), decimal.Decimal(0))
        return float((total / len(a)).sqrt())


@settings(max_examples=40, deadline=None, database=None)
@given(hnp.arrays(np.float64, st.integers(1, 30),
                  elements=st.floats(-1e306, 1e306, allow_nan=False, allow_subnormal=True)))
@pytest.mark.slow
def test_rms_agrees_with_exact_arithmetic(x):
    got = signals.rms(x)
    assert math.isfinite(got) and got >= 0.0
    assert got == pytest.approx(_exact_rms(x), rel=1e-14, abs=1e-320)


# -- property-based: malformed arrays get a clear error or a correct finite result --------------
FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=64)
GOOD_OMEGA = st.floats(1e-3, 1e7)
SHAPES = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)

#: Arrays of the wrong kind: complex, text, bytes, booleans, objects, integers and floats
#: with NaN and infinities mixed in, of any shape (empty and 0-d ones included).
MALFORMED = st.one_of(
    hnp.arrays(np.complex128, SHAPES),
    hnp.arrays(hnp.unicode_string_dtypes(max_len=4), SHAPES),
    hnp.arrays(hnp.byte_string_dtypes(max_len=4), SHAPES),
    hnp.arrays(np.bool_, SHAPES),
    hnp.arrays(object, SHAPES, elements=st.one_of(ANY_FLOAT, st.none(), st.text(max_size=3))),
    hnp.arrays(np.int64, SHAPES, elements=st.integers(-10**6, 10**6)),
    hnp.arrays(np.float64, SHAPES, elements=ANY_FLOAT),
    hnp.arrays(np.float32, SHAPES),
    st.lists(st.one_of(ANY_FLOAT, st.complex_numbers(), st.text(max_size=3), st.booleans(),
                       st.none(), st.integers(-10**400, 10**400)), max_size=5),
    st.lists(st.lists(FINITE, max_size=3), max_size=3),  # ragged nestings
    st.one_of(st.text(max_size=5), st.binary(max_size=3), st.none(), ANY_FLOAT),
)


def _half(good, bad=MALFORMED):
    """``good`` or ``bad`` with even odds (``one_of`` would weigh each branch of ``bad``)."""
    return st.booleans().flatmap(lambda ok: good if ok else bad)


#: Grids, good half the time, so that the properties see results as well as refusals.
GRIDS = _half(st.one_of(hnp.arrays(np.float64, SHAPES, elements=GOOD_OMEGA),
                        st.lists(GOOD_OMEGA, min_size=1, max_size=6),
                        hnp.arrays(np.float64, st.integers(1, 5),
                                   elements=st.floats(1e-12, 1e12))))
#: Measured data: a strictly increasing grid and a response of its length (a NaN, an
#: infinity or a zero now and then), good half the time; else malformed either or both.
GOOD_FRD = st.lists(GOOD_OMEGA, min_size=2, max_size=6, unique=True).map(sorted).flatmap(
    lambda w: st.tuples(st.just(w), st.lists(st.complex_numbers(allow_nan=True,
                                                                allow_infinity=True),
                                             min_size=len(w), max_size=len(w))))
FRD_DATA = _half(GOOD_FRD, st.tuples(st.one_of(MALFORMED, GOOD_FRD.map(lambda d: d[0])),
                                     st.one_of(MALFORMED, GOOD_FRD.map(lambda d: d[1]))))


PFORE = rl.pfore(100.0, 1.0, 0.2)
PFORE_PADDED = rl.ResetElement(np.diag([float(PFORE.A_R[0, 0]), -1e3]),
                               [[float(PFORE.B_R[0, 0])], [0.0]],
                               [[float(PFORE.C_R[0, 0]), 0.0]], PFORE.D_R,
                               np.diag([float(PFORE.A_rho[0, 0]), 1.0]))


def _refused_or_finite(call, *names):
    """``call()``'s result, or None if it raised a TypeError/ValueError naming one of
    ``names``; any other exception propagates (and fails the test)."""
    try:
        out = call()
    except (TypeError, ValueError) as exc:
        assert any(n in str(exc) for n in names), f"the message names none of {names}: {exc}"
        event(f"refused: {type(exc).__name__}")
        return None
    event("computed")
    return out


@pytest.mark.slow
@settings(max_examples=40, deadline=None, database=None)
@given(GRIDS)
def test_hosidf_refuses_or_is_finite(omega):
    h = _refused_or_finite(lambda: rl.hosidf(PFORE, omega), "omega")
    if h is not None:
        w = np.asarray(omega, dtype=float)
        assert h.shape == w.shape and np.all(np.isfinite(h))
        # the one-state formulas against the general (matrix) route: the same element with
        # a second state that nothing drives, nothing reads and no reset touches
        assert np.allclose(h, rl.hosidf(PFORE_PADDED, w), rtol=1e-9, atol=0)


@pytest.mark.slow
@settings(max_examples=40, deadline=None, database=None)
@given(_half(hnp.arrays(np.float64, st.integers(1, 20), elements=FINITE)))
def test_rms_refuses_or_is_finite(x):
    r = _refused_or_finite(lambda: signals.rms(x), "x")
    if r is not None:
        a = np.asarray(x, dtype=float)
        assert a.ndim == 1 and a.size >= 1 and math.isfinite(r)
        assert r == pytest.approx(_exact_rms(a), rel=1e-14, abs=1e-320)


@pytest.mark.slow
@settings(max_examples=40, deadline=None, database=None)
@given(FRD_DATA)
def test_as_frd_refuses_or_is_finite(data):
    omega, response = data
    frd = _refused_or_finite(lambda: rl.as_frd(omega, response), "omega", "response")
    if frd is not None:
        w, h = np.asarray(frd.omega), np.asarray(frd.frdata).reshape(-1)
        assert np.array_equal(w, np.asarray(omega, dtype=float))
        assert np.array_equal(h, np.asarray(response, dtype=complex))
        assert np.all(np.isfinite(h)) and np.all(h != 0) and np.all(np.diff(w) > 0)


@pytest.mark.slow
@settings(max_examples=40, deadline=None, database=None)
@given(GRIDS)
def test_open_loop_refuses_or_is_finite(omega):
    L = _refused_or_finite(lambda: LOOP.open_loop(omega), "omega")
    if L is not None:
        w = np.asarray(omega, dtype=float)
        assert L.shape == w.shape and np.all(np.isfinite(L))
        # the describing-function loop: the element's H_1 times the linear chain, by hand
        g = 1e6 / ((1j * w) ** 2 + 200.0 * (1j * w) + 1e6)
        c = 1.0 * (1.0 + hz_to_rad(10.0) / (1j * w))
        h1 = rl.hosidf(rl.pfore(100.0, 1.0, 0.0), w)
        assert np.allclose(L, h1 * c * g, rtol=1e-9, atol=0)
