"""Linear blocks: the paper's forms and the fractional fit."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import resetlab as rl
from resetlab.paper import case_cglp
from resetlab.units import hz_to_rad


def test_notch_form():
    w = 2000.0
    n = rl.notch(w, 40.0, 5.0)
    s = 1j * np.array([100.0, w, 1e5])
    expected = ((s / w) ** 2 + s / (40 * w) + 1) / ((s / w) ** 2 + s / (5 * w) + 1)  # Eq. (15)
    assert_allclose(n(s), expected, rtol=1e-12)
    assert_allclose(abs(n(1j * w)), 5 / 40, rtol=1e-12)  # depth Q2/Q1 at the centre


def test_nrc_dc_gain_and_allpass():
    c = rl.nrc(2.0, 1000.0)
    assert_allclose(c(0j), -2.0)
    assert_allclose(np.abs(c(1j * np.geomspace(1, 1e6, 20))), 2.0, rtol=1e-12)
    assert rl.nrc_gain(-0.5, 1.0) == 2.0


def test_pi_lowpass_leadlag():
    assert_allclose(rl.pi_controller(2.0, 10.0)(10j), 2 * (1 + 10 / 10j))
    assert_allclose(rl.lowpass(5.0)(5j), 5 / (5 + 5j))
    assert_allclose(rl.lead_lag(1.0, 10.0)(0j), 1.0)


@pytest.mark.parametrize("lam", [-0.4, -0.9, 0.5])
def test_fractional_fit(lam):
    """Second-order fit of Eq. (24) over [w_L/10, 10 w_H]: below 0.1 % relative error.

    The fit error is computed by the fit; the bound is what a second-order fit of
    a fractional term over 2.6 decades is expected to give (seen 1e-4..3e-4).
    """
    cl = rl.fractional_lead_lag(hz_to_rad(200), hz_to_rad(800), lam)
    fit = cl.fit(order=2)
    assert fit.max_rel_error < 1e-3
    assert np.all(np.real(fit.sys.poles()) < 0)
    # independent evaluation of the error on a grid of its own
    w = np.geomspace(*cl.default_band(), 977)
    assert np.max(np.abs(fit.sys(1j * w) / cl(1j * w) - 1)) < 1.5 * fit.max_rel_error + 1e-9


def test_fit_order_improves_error():
    cl = rl.fractional_lead_lag(hz_to_rad(200), hz_to_rad(800), -0.9)
    errors = [cl.fit(order=k).max_rel_error for k in (1, 2, 3)]
    assert errors[0] > errors[1] > errors[2]


def test_fit_recovers_rational_exactly():
    true = rl.lead_lag(30.0, 300.0) * rl.notch(1000.0, 2.0, 0.5)
    w = np.geomspace(1, 1e5, 300)
    fit = rl.fit_rational(w, true(1j * w), order=3)
    assert fit.max_rel_error < 1e-8


def test_bad_inputs():
    with pytest.raises(ValueError, match="omega_H must be > omega_L"):
        rl.fractional_lead_lag(800.0, 200.0, 0.5)
    with pytest.raises(ValueError, match="order must be an integer"):
        rl.fit_rational([1.0, 2.0], [1.0, 1.0], order=0)
    with pytest.raises(ValueError, match="omega_n must be > 0"):
        rl.notch(-1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="q_den must be > 0"):
        rl.notch(1.0, 1.0, 0.0)
    with pytest.raises(TypeError, match="k_p must be a real number"):
        rl.pi_controller("1", 1.0)


def test_shaping_filter_structure():
    # C_s = R_bl/(N_s1 N_s2 C_L): with lam = 0 and Q = 1 it is exactly R_bl
    cg = case_cglp(4)
    rbl = cg.reset_element.base_linear
    cs = rl.shaping_filter(rbl, hz_to_rad(200), hz_to_rad(800), 0.0, 1.0)
    w = np.geomspace(10, 1e5, 50)
    assert_allclose(cs(1j * w), rbl(1j * w), rtol=1e-6)


def test_evaluate_is_python_control_s_own_response_bit_for_bit():
    """A SISO transfer function is evaluated by evaluate's own path: the same numbers as
    python-control's call, on a grid and on one frequency; a state-space system goes through
    python-control, and a MIMO system is refused, named."""
    import control as ct

    from resetlab.paper import paper_case

    loop = paper_case(7)
    blocks = [loop.tracking, loop.damping, rl.lti.notch(hz_to_rad(710.0), 0.2, 0.5),
              rl.lti.lowpass(hz_to_rad(3000.0)), ct.tf([2.0], [1.0])]
    for block in blocks:
        assert type(block) is ct.TransferFunction
        for w in (hz_to_rad(np.geomspace(1.0, 1e4, 301)), np.array([hz_to_rad(273.0)])):
            want = block(1j * w, warn_infinite=False)
            np.testing.assert_array_equal(rl.lti.evaluate(block, w), want)
    w = hz_to_rad(np.geomspace(1.0, 1e4, 31))
    ss = ct.tf2ss(loop.tracking)
    np.testing.assert_array_equal(rl.lti.evaluate(ss, w), ss(1j * w, warn_infinite=False))
    mimo = ct.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]])
    with pytest.raises(ValueError, match=r"^sys must be SISO; got 2 inputs, 1 outputs$"):
        rl.lti.evaluate(mimo, w)
