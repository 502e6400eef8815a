"""resetlab._brent.brentq_many against scipy.optimize.brentq, bracket by bracket and bit for bit,
and the margins it refines against the scalar route."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from resetlab import margins
from resetlab._brent import brentq_many
from resetlab.paper.cases import paper_case

#: Test functions with a sign change on [0.5, 3]: smooth, flat, steep, polynomial, oscillating.
FUNCTIONS = [
    lambda x, c: np.cos(x) - c,
    lambda x, c: np.tanh(20.0 * (x - 1.0 - c)),
    lambda x, c: (x - 1.0 - c) ** 3,
    lambda x, c: np.exp(x) - 3.0 - c,
    lambda x, c: np.log(x) - 0.3 * c,
    lambda x, c: np.sign(x - 1.5 - c) * 1e-3,  # a step: bisection only
]


def _scalar(i, c):
    return lambda x: float(FUNCTIONS[i](np.array([x]), c)[0])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(FUNCTIONS) - 1), st.floats(-0.4, 0.4),
                          st.sampled_from([1e-12, 1e-6, 1e-3]), st.sampled_from([1e-14, 1e-8])),
                min_size=1, max_size=8))
def test_each_root_is_brentqs_bit_for_bit(brackets):
    rtol = min(r for *_, r in brackets)  # one rtol for all, as the margins use
    kinds = np.array([i for i, *_ in brackets])
    shifts = np.array([c for _, c, *_ in brackets])

    def f(x, which):
        out = np.empty_like(x)
        for j in range(x.size):
            out[j] = FUNCTIONS[kinds[which[j]]](x[j:j + 1], shifts[which[j]])[0]
        return out

    a, b = [0.5] * len(brackets), [3.0] * len(brackets)
    xtol = [t for *_, t, _ in brackets]
    try:
        expected = [brentq(_scalar(i, c), 0.5, 3.0, xtol=t, rtol=rtol) for i, c, t, _ in brackets]
    except RuntimeError:  # brentq gives up on one (a triple root at a tight xtol): so must we
        with pytest.raises(RuntimeError, match="did not converge"):
            brentq_many(f, a, b, xtol, rtol)
    else:
        assert brentq_many(f, a, b, xtol, rtol) == expected


def test_a_root_at_a_bracket_end_is_returned_exactly():
    roots = brentq_many(lambda x, w: x - np.array([1.0, 2.0])[w], [1.0, 0.0], [3.0, 2.0],
                        [1e-12, 1e-12], 1e-14)
    assert roots == [1.0, 2.0]


def test_no_brackets_gives_no_roots():
    assert brentq_many(lambda x, w: x, [], [], [], 1e-14) == []


@pytest.mark.parametrize("kwargs, error, match", [
    ({"a": [0.0, 1.0]}, ValueError, "a, b and xtol must have one length; got 2, 1 and 1"),
    ({"xtol": [0.0]}, ValueError, r"xtol must be > 0; got \[0.0\]"),
    ({"rtol": 1e-17}, ValueError, r"rtol must be >= .* \(4 eps\); got 1e-17"),
    ({"b": [0.5]}, ValueError, "f.a. and f.b. must have different signs"),
    ({"maxiter": 2}, RuntimeError, "did not converge on .* in 2 iterations"),
])
def test_bad_input_is_refused_with_its_name(kwargs, error, match):
    args = {"a": [0.1], "b": [3.0], "xtol": [1e-12], "rtol": 1e-14} | kwargs
    with pytest.raises(error, match=match):
        brentq_many(lambda x, w: np.cos(x), **args)


@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_a_value_that_is_not_finite_is_refused(value):
    with pytest.raises(ValueError, match="f of bracket 0 is .* at x = .*; Brent's method needs a "
                                         "finite value"):
        brentq_many(lambda x, w: np.where(x > 2.0, value, np.cos(x)), [0.1], [3.0], [1e-12], 1e-14)


def test_a_function_of_the_wrong_shape_is_refused():
    with pytest.raises(ValueError, match="f must return one value per point; got shape"):
        brentq_many(lambda x, w: np.zeros(3), [0.1], [3.0], [1e-12], 1e-14)


def _scalar_margins(w, L):
    """omega_b, PM and (omega_pc, GM) refined one bracket at a time by scipy's brentq, with
    the margins' tolerances."""
    def refine(f, k):
        return float(brentq(lambda x: float(f(np.array([x]))[0]), w[k - 1], w[k],
                            xtol=margins._XTOL_REL * w[k], rtol=margins._RTOL))

    lv = L(w)
    wb = refine(lambda v: np.log(np.abs(L(v))), int(margins.sign_changes(np.log(np.abs(lv)))[0]))
    pm = float(np.angle(-complex(L(np.array([wb]))[0])))
    wpc, gm = np.nan, np.inf
    for _, k in margins._phase_brackets(np.log(w), np.unwrap(np.angle(lv))):
        at = refine(lambda v: np.sin(np.angle(L(v))), k)
        g = 1.0 / abs(complex(L(np.array([at]))[0]))
        if at > wb and g < gm:
            wpc, gm = at, g
    return wb, pm, wpc, gm


@pytest.mark.parametrize("case", [1, 2, 5, 7])
def test_loop_margins_are_the_scalar_routes_bit_for_bit(case):
    loop = paper_case(case)
    w = np.geomspace(2 * np.pi * 10.0, 2 * np.pi * 5e3, 600)
    m = margins.loop_margins(w, loop.open_loop)
    wb, pm, wpc, gm = _scalar_margins(w, loop.open_loop)
    assert (m.omega_b, m.phase_margin, m.gain_margin) == (wb, pm, gm)
    assert m.omega_pc == wpc or (math.isnan(m.omega_pc) and math.isnan(wpc))
