"""Dual-loop analysis against python-control and between its two routes."""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import resetlab as rl
from resetlab.paper import case_cglp, case_shaping, paper_case
from resetlab.units import hz_to_rad


@pytest.fixture
def blocks(rational_plant):
    """The delay-free plant of conftest.py, so python-control can do the loop algebra."""
    damping = rl.nrc(rl.nrc_gain(rational_plant.dc_gain, 1.0), 8 * hz_to_rad(710))
    tracking = rl.pi_controller(0.05, hz_to_rad(10)) * rl.lowpass(hz_to_rad(5000))
    return rational_plant, damping, tracking


W = hz_to_rad(np.geomspace(1, 5000, 3000))


def test_linear_loop_equals_python_control(blocks):
    plant, damping, tracking = blocks
    loop = rl.DualLoop(plant, damping, tracking)
    L_ct = tracking * ct.feedback(plant.undelayed(), damping)
    S_ct, T_ct = ct.feedback(1, L_ct), ct.feedback(L_ct, 1)
    w = W[::30]
    # same algebra by two routes; rounding only (state-space vs direct evaluation)
    assert_allclose(loop.open_loop(w), L_ct(1j * w), rtol=1e-9)
    assert_allclose(loop.sensitivity(w), S_ct(1j * w), rtol=1e-9)
    assert_allclose(loop.complementary(w), T_ct(1j * w), rtol=1e-9)
    assert np.all(loop.sensitivity(w, 3) == 0)


def test_margins_against_stability_margins(blocks):
    plant, damping, tracking = blocks
    loop = rl.DualLoop(plant, damping, tracking)
    m = loop.margins(W)
    L_ct = tracking * ct.feedback(plant.undelayed(), damping)
    gms, pms, _, wpcs, wgcs, _ = ct.stability_margins(L_ct, returnall=True)
    assert_allclose(m.omega_b, np.min(wgcs), rtol=1e-7)  # both refine a root: rounding
    assert_allclose(np.rad2deg(m.phase_margin), pms[np.argmin(wgcs)], atol=1e-6)
    above = (wpcs > m.omega_b) & (wpcs < W[-1])
    i = np.argmin(np.where(above, gms, np.inf))  # the smallest margin above the crossover
    assert_allclose(m.omega_pc, wpcs[i], rtol=1e-7)
    assert_allclose(m.gain_margin, gms[i], rtol=1e-6)


def test_bandwidth_is_a_3db_crossing(blocks):
    loop = rl.DualLoop(*blocks)
    wc = loop.bandwidth(W)
    db = 20 * np.log10(abs(loop.complementary([wc])[0]))
    assert min(abs(db + 3.0), abs(db - 3.0)) < 1e-6  # refined root of |T| = +-3 dB
    below = W[W < wc]
    assert np.all(np.abs(20 * np.log10(np.abs(loop.complementary(below)))) < 3.0)


@pytest.mark.slow
@pytest.mark.parametrize("k", [4, 7])
def test_paper_formulas_equal_pseudo_sensitivity(blocks, k):
    """Eq. (10) and the pseudo-sensitivity route give the same S_er,n (resetlab.loop docstring)."""
    plant, damping, tracking = blocks
    cg = case_cglp(k)
    loop = rl.DualLoop(plant, damping, cg.linear_part * tracking, reset=cg.reset_element,
                       shaping=case_shaping(k))
    w = W[::20]
    ps = loop.pseudo_sensitivity(w, n_harmonics=7)
    for row, n in enumerate(ps.harmonics):
        assert_allclose(ps.S[row], loop.sensitivity(w, int(n)), rtol=1e-9, atol=1e-15)
    assert_allclose(loop.complementary(w, 3), -loop.sensitivity(w, 3), rtol=1e-12)


@pytest.mark.slow
def test_no_reset_equals_base_linear(blocks):
    plant, damping, tracking = blocks
    cg = case_cglp(5)
    r = cg.reset_element
    never = rl.ResetElement(r.A_R, r.B_R, r.C_R, r.D_R, 1.0)
    loop = rl.DualLoop(plant, damping, cg.linear_part * tracking, reset=never)
    lin = rl.DualLoop(plant, damping, cg.base_linear * tracking)
    assert_allclose(loop.open_loop(W), lin.open_loop(W), rtol=1e-9)


def test_linear_pseudo_sensitivity_predicts_two_crossings(blocks):
    ps = rl.DualLoop(*blocks).pseudo_sensitivity(W[::100])
    assert np.all(ps.resets_per_period == 2) and np.all(ps.sigma2 == 0)


def test_unstable_loop_raises(blocks):
    plant, damping, _ = blocks
    with pytest.raises(rl.UnstableLoopError, match="unstable"):
        rl.DualLoop(plant, damping, rl.pi_controller(5.0, hz_to_rad(10)))


def test_measured_data_plant(blocks):
    plant, damping, tracking = blocks
    grid = hz_to_rad(np.geomspace(0.5, 12000, 20000))  # 0.05 % spacing: ~1/40 of the 2 % mode width
    frd = ct.frd(plant(1j * grid), grid)
    with pytest.warns(UserWarning, match="not checked"):
        loop = rl.DualLoop(frd, damping, tracking)
    model = rl.DualLoop(plant, damping, tracking)
    w = hz_to_rad(np.geomspace(1, 3000, 200))
    # linear interpolation in log-log: error ~ (spacing/mode width)^2, about 1e-4 at worst here
    assert_allclose(loop.open_loop(w), model.open_loop(w), rtol=1e-3)
    with pytest.raises(ValueError, match="outside the measured range"):
        loop.open_loop(w, n=5)  # 5 x 3000 Hz is beyond the data


def test_bad_inputs(blocks):
    plant, damping, tracking = blocks
    with pytest.raises(TypeError, match="tracking must be"):
        rl.DualLoop(plant, damping, 3.0)
    with pytest.raises(ValueError, match="shaping needs a reset"):
        rl.DualLoop(plant, damping, tracking, shaping=rl.lead_lag(1.0, 2.0))
    loop = rl.DualLoop(plant, damping, tracking)
    with pytest.raises(ValueError, match="does not cross 0 dB"):
        loop.margins(hz_to_rad(np.geomspace(200, 300, 10)))
    with pytest.raises(ValueError, match="strictly increasing"):
        loop.margins(W[::-1])
    with pytest.raises(ValueError, match="case must be an integer 1..7"):
        paper_case(8, plant=plant)


def test_nrc_inner_loop_has_its_pole_at_zero():
    """gamma = 1: 1 + G(0) C_d(0) = 0, so G/(1 + G C_d) grows like 1/omega at low frequency."""
    loop = paper_case(1)
    g0 = loop.plant(0j)
    assert abs(1 + g0 * loop.damping(0j)) < 1e-12
    w = np.array([1e-2, 1e-1])
    p = np.abs(loop.damped_plant(w))
    np.testing.assert_allclose(p[0] / p[1], 10.0, rtol=1e-3)  # integrator-like slope
    assert np.all(loop.closed_loop_poles().real < 0)  # and the outer loop closes it stably


# -- the fast routes against the previous implementations --------------------------------------
def _previous_over_period(loop, w, orders, S, samples):
    """The pseudo-sensitivity's reconstruction before issue 9 (kept as the reference): the sine
    of every harmonic, frequency and sample, then one count_sign_changes per frequency."""
    from resetlab.lti import evaluate
    from resetlab.signals import count_sign_changes

    phase = 2 * np.pi * np.arange(samples) / samples

    def over_period(c):  # sum_n |c_n| sin(n theta + angle c_n)
        return np.sum(np.abs(c)[:, :, None] * np.sin(orders[:, None, None] * phase
                                                     + np.angle(c)[:, :, None]), axis=0)

    c_s = (np.ones((orders.size, w.size)) if loop.shaping is None
           else np.vstack([evaluate(loop.shaping, n * w) for n in orders]))
    n_r = np.array([count_sign_changes(row, periodic=True) for row in over_period(c_s * S)])
    return np.max(np.abs(over_period(S)), axis=1), n_r


@pytest.mark.slow
@pytest.mark.parametrize("k", range(1, 8))
def test_pseudo_sensitivity_reconstruction_equals_previous(k):
    """The paper's cases on the calibrated plant, 20 Hz-2 kHz: the same resets per period and
    the same peak error (to rounding) as the previous reconstruction."""
    loop = paper_case(k)
    ps = loop.pseudo_sensitivity(hz_to_rad(np.geomspace(20.0, 2000.0, 600)))
    peak, n_r = _previous_over_period(loop, ps.omega, ps.harmonics, ps.S, 1024)
    assert_array_equal(ps.resets_per_period, n_r)
    assert_allclose(ps.magnitude, peak, rtol=1e-13)
    if k == 5:
        assert np.any(n_r > 2)  # multiple resets are in the comparison


@pytest.mark.slow
def test_period_reconstruction_on_random_harmonics(rng):
    """Random harmonics against the previous route, and rows with exact zeros: without
    imaginary parts the trigger is 0 at theta = 0, exactly when every c_n > 0 (the previous
    route then missed the crossing there: an odd count, impossible for a periodic signal;
    with a negative c_n its sin(pi) = 1.2e-16 gave a tiny signed value), and it is zero
    throughout without any harmonic."""
    from resetlab.loop import _over_period

    class NoShaping:
        shaping = None

    orders = np.arange(1, 10, 2)
    S = rng.normal(size=(5, 400)) * np.exp(rng.normal(scale=3.0, size=(5, 1))) + 1j * rng.normal(
        size=(5, 400))
    S[:, :40] = S[:, :40].real  # q(0) = sum Im c_n = 0 exactly
    S[:, 40:45] = 0.0
    S[1:, 45:80] *= 3.0  # strong harmonics: many crossings
    for samples in (36, 1024):
        peak, n_r = _over_period(S, S, orders, samples)
        peak0, n_r0 = _previous_over_period(NoShaping(), np.ones(400), orders, S, samples)
        assert_array_equal(n_r[40:], n_r0[40:])
        assert_array_equal(n_r[:40], n_r0[:40] + n_r0[:40] % 2)  # the crossing at theta = 0
        assert np.all(n_r % 2 == 0) and np.any(n_r0[:40] % 2 == 1)
        assert_allclose(peak, peak0, rtol=1e-12, atol=1e-300)
        assert np.all(n_r[40:45] == 0) and n_r.max() > 2


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [0.0, 0.4, -0.3])
def test_one_state_hosidf_equals_the_matrix_route(gamma):
    """The scalar formulas of a one-state element against the matrix route of the same element
    with a second, disconnected state (B and C zero on it), shaped trigger included."""
    a, b, c, d = -hz_to_rad(200.0), hz_to_rad(200.0), 1.3, 0.2
    one = rl.ResetElement(a, b, c, d, gamma)
    two = rl.ResetElement(np.diag([a, -500.0]), [b, 0.0], [[c, 0.0]], d, np.diag([gamma, 0.5]))
    w = hz_to_rad(np.geomspace(1.0, 5000.0, 400))
    shaping = rl.lead_lag(hz_to_rad(80.0), hz_to_rad(400.0))
    for n in (1, 3, 5):
        for cs in (None, shaping):
            assert_allclose(rl.hosidf(one, w, n, cs), rl.hosidf(two, w, n, cs), rtol=1e-12)


@pytest.mark.slow
def test_remembered_blocks_follow_changes(blocks):
    """The loop remembers block responses by the blocks' contents: reassigning a block, or
    changing a python-control system in place, is seen; results are never shared arrays."""
    plant, damping, tracking = blocks
    cg = case_cglp(7)
    w = W[::10]
    loop = rl.DualLoop(plant, damping, cg.linear_part * tracking, reset=cg.reset_element,
                       shaping=case_shaping(7))
    first = loop.sensitivity(w)
    h = loop.reset_hosidf(w)
    h *= 2.0  # the caller's copy
    assert_array_equal(loop.reset_hosidf(w), h / 2.0)
    assert_array_equal(loop.sensitivity(w), first)
    loop.tracking = 1.2 * loop.tracking
    fresh = rl.DualLoop(plant, damping, loop.tracking, reset=cg.reset_element,
                        shaping=case_shaping(7))
    assert_array_equal(loop.sensitivity(w), fresh.sensitivity(w))
    loop.shaping.num_array[0, 0][-1] *= 1.5  # in place
    fresh.shaping = loop.shaping
    changed = loop.sensitivity(w, 3)
    assert_array_equal(changed, rl.DualLoop(plant, damping, loop.tracking, cg.reset_element,
                                            loop.shaping).sensitivity(w, 3))
    assert not np.array_equal(changed, rl.DualLoop(plant, damping, loop.tracking,
                                                   cg.reset_element, case_shaping(7)
                                                   ).sensitivity(w, 3))
