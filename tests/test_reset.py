"""Reset elements, CgLp and its design."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import resetlab as rl
from resetlab.paper.results import load_expected
from resetlab.units import deg_to_rad, hz_to_rad, mag_to_db, rad_to_hz


def test_element_validation():
    with pytest.raises(ValueError, match=r"\|gamma\| <= 1"):
        rl.ResetElement(-1.0, 1.0, 1.0, 0.0, 1.5)
    with pytest.raises(ValueError, match="A_rho must be diagonal"):
        rl.ResetElement(-np.eye(2), [1, 1], [1, 1], 0.0, [[0.0, 0.1], [0.0, 0.0]])
    with pytest.raises(ValueError, match="A_rho must be square"):
        rl.ResetElement(-np.eye(2), [1, 1], [1, 1], 0.0, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="A_R must be square"):
        rl.ResetElement(np.zeros((2, 3)), [1, 1], [1, 1], 0.0, 0.0)
    with pytest.raises(ValueError, match="B_R must have shape"):
        rl.ResetElement(-np.eye(2), [1, 1, 1], [1, 1], 0.0, 0.0)
    with pytest.raises(ValueError, match="C_R must have shape"):
        rl.ResetElement(-np.eye(2), [1, 1], [1], 0.0, 0.0)
    with pytest.raises(ValueError, match="A_R must be finite"):
        rl.ResetElement(np.nan, 1.0, 1.0, 0.0, 0.0)


def test_element_is_frozen():
    R = rl.clegg()
    with pytest.raises(AttributeError):
        R.D_R = 1.0
    with pytest.raises(ValueError):
        R.A_R[0, 0] = 3.0  # read-only array


def test_scalar_gamma_broadcasts():
    R = rl.ResetElement(-np.eye(3), np.ones(3), np.ones(3), 0.0, 0.25)
    assert_allclose(R.gamma, [0.25] * 3)


def test_table_ii_omega_r(table_ii_case):
    # Eq. (21) with gamma = 0 gives Table II's omega_r within 1e-4 Hz: half a unit of the printed
    # last digit (5e-5) plus the printed omega_l's rounding carried through Eq. 21 (0.618 x 5e-5)
    k, cg = table_ii_case
    printed = next(e.value for e in load_expected("cglp_hosidf")
                   if (e.artefact, e.case, e.quantity) == ("Table II", k, "omega_r"))
    assert_allclose(rad_to_hz(cg.omega_r), printed, rtol=0, atol=1e-4)


def test_cglp_unity_gain_at_dc_and_high_frequency(table_ii_case):
    _, cg = table_ii_case
    bl = cg.base_linear
    assert_allclose(abs(bl(1e-6j)), 1.0, rtol=1e-6)
    assert_allclose(abs(bl(1e9j)), 1.0, rtol=1e-5)
    # also the first harmonic: reset has no effect far below and far above the corners
    assert_allclose(np.abs(cg.hosidf([1e-2, 1e7])), 1.0, rtol=2e-3)


def test_cglp_phase_lead_bounded_below(table_ii_case):
    # the paper: "below this frequency the additional phase lag remains small (< 3 deg)"
    _, cg = table_ii_case
    w = hz_to_rad(np.geomspace(1, 150, 200))
    assert np.rad2deg(np.angle(cg.hosidf(w))).min() > -3.0


def test_design_round_trip(table_ii_case):
    """design_cglp recovers omega_f where the Table II design has phase phi_l."""
    k, cg = table_ii_case
    phi = deg_to_rad({2: 5, 3: 10, 4: 15, 5: 20}[k])
    w = hz_to_rad(np.linspace(200, 400, 2001))
    ph = np.angle(cg.hosidf(w))
    i = np.flatnonzero(np.diff(np.sign(ph - phi)))[0]
    from scipy.optimize import brentq

    wc = brentq(lambda x: np.angle(cg.hosidf([x]))[0] - phi, w[i], w[i + 1], xtol=1e-12)
    got = rl.design_cglp(phi, wc, cg.omega_l, 0.0)
    assert_allclose(got.omega_f, cg.omega_f, rtol=1e-9)  # closed form: rounding only


def test_design_with_shaping_reaches_phase():
    cs = rl.lead_lag(hz_to_rad(100), hz_to_rad(900))
    cg = rl.design_cglp(deg_to_rad(12), hz_to_rad(300), hz_to_rad(200), 0.2, shaping=cs)
    assert_allclose(np.angle(cg.hosidf([hz_to_rad(300)], shaping=cs)[0]), deg_to_rad(12),
                    atol=1e-10)


def test_design_unreachable_phase():
    with pytest.raises(ValueError, match="not reachable"):
        rl.design_cglp(deg_to_rad(80), hz_to_rad(300), hz_to_rad(200), 0.0)


def test_cglp_bad_corners():
    with pytest.raises(ValueError, match="omega_f must be > omega_l"):
        rl.CgLp.from_corners(100.0, 100.0, 0.0)
    with pytest.raises(ValueError, match="gamma must be in"):
        rl.CgLp.from_corners(100.0, 200.0, -1.0)
    with pytest.raises(ValueError, match="omega_l must be > 0"):
        rl.CgLp.from_corners(-1.0, 200.0, 0.0)


def test_gain_variation_is_small(table_ii_case):
    # first-harmonic gain of the Table II designs stays within a few dB everywhere
    _, cg = table_ii_case
    g = mag_to_db(cg.hosidf(hz_to_rad(np.geomspace(1, 1e4, 300))))
    assert g.min() > -3 and g.max() < 4


def test_phase_crossing_and_lead_peak_of_a_cglp():
    # CgLp.phase_crossing and CgLp.phase_lead_peak locate the crossing and the peak
    cg = rl.design_cglp(deg_to_rad(15.0), hz_to_rad(316.2), hz_to_rad(205.548), 0.0)
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 2000))
    x = cg.phase_crossing(deg_to_rad(15.0), w)
    # the design's closed form puts 15 deg at 316.2 Hz; the first crossing of 15 deg is there
    # or below (the lead rises through 15 deg to its peak): Brent's refinement to 1e-9
    assert np.angle(cg.hosidf(np.array([x]))[0]) == pytest.approx(deg_to_rad(15.0), abs=1e-9)
    w_pk, ph_pk = cg.phase_lead_peak(w)
    assert w_pk > x and ph_pk > deg_to_rad(15.0)
    with pytest.raises(ValueError, match="never reaches"):
        cg.phase_crossing(deg_to_rad(80.0), w)
