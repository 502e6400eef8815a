"""The general reset loop: identities between its structures, its two analysis routes,
measured data, and the stability angle (the simulator's checks are in test_resetloop_sim)."""

import warnings

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import resetlab as rl
from resetlab.stability import theta_n as theta_from_frfs
from resetlab.units import hz_to_rad

W = hz_to_rad(np.geomspace(1.0, 3000.0, 301))


@pytest.fixture
def parts(rational_plant):
    """A CgLp with a shaping filter and an NRC around the delay-free plant of conftest.py."""
    cg = rl.design_cglp(np.deg2rad(25.0), hz_to_rad(150.0), hz_to_rad(60.0), gamma=0.2)
    damping = rl.nrc(rl.nrc_gain(rational_plant.dc_gain, 1.0), 8 * hz_to_rad(710))
    tracking = rl.pi_controller(0.3, hz_to_rad(15)) * rl.lowpass(hz_to_rad(3000))
    shaping = rl.lead_lag(hz_to_rad(40.0), hz_to_rad(400.0))
    return rational_plant, cg, damping, tracking, shaping


def _notch_pair():
    """The toolbox's complementary nonlinearity-shaping filter F (Q 3 over Q 2, 27.5 Hz)."""
    wn = hz_to_rad(27.5)
    return ct.tf([1 / wn**2, 1 / (3 * wn), 1], [1 / wn**2, 1 / (2 * wn), 1])


def test_dual_loop_is_the_special_case(parts):
    plant, cg, damping, tracking, shaping = parts
    dual = rl.DualLoop(plant, damping, cg.linear_part * tracking, cg.reset_element, shaping)
    general = rl.ResetLoop(plant, cg, c_pos=tracking, damping=damping, shaping=shaping)
    assert dual.tracking is dual.c_pos
    for n in (1, 3, 5):  # the same formulas on the same blocks: equal to rounding
        assert_allclose(general.open_loop(W, n), dual.open_loop(W, n), rtol=1e-12)
        assert_allclose(general.sensitivity(W, n), dual.sensitivity(W, n), rtol=1e-12)
    a, b = general.pseudo_sensitivity(W[::10]), dual.pseudo_sensitivity(W[::10])
    assert_allclose(a.S, b.S, rtol=1e-12, atol=1e-15)
    assert_array_equal(a.resets_per_period, b.resets_per_period)


def test_feedthrough_in_the_element_or_in_c_par(parts):
    """D_R inside the reset element or as the parallel path C_par: the same loop (the
    toolbox's convention moves it to C_par)."""
    plant, cg, damping, tracking, shaping = parts
    pos = cg.linear_part * tracking
    inside = rl.ResetLoop(plant, cg.reset_element, c_pos=pos, damping=damping, shaping=shaping)
    beside = rl.ResetLoop(plant, cg.reset_element.without_feedthrough(), c_par=cg.D_R,
                          c_pos=pos, damping=damping, shaping=shaping)
    for n in (1, 3):
        assert_allclose(beside.open_loop(W, n), inside.open_loop(W, n), rtol=1e-12)
        assert_allclose(beside.sensitivity(W, n), inside.sensitivity(W, n), rtol=1e-9)
    a, b = beside.pseudo_sensitivity(W[::10]), inside.pseudo_sensitivity(W[::10])
    assert_allclose(a.S, b.S, rtol=1e-9, atol=1e-14)
    assert_array_equal(a.resets_per_period, b.resets_per_period)
    # the stability angle is the same too (M_1, M_2, M_3 do not depend on where D_R sits)
    assert_allclose(beside.theta_n(W), inside.theta_n(W), atol=1e-9)


def test_complementary_pre_and_post_filters(parts):
    """C_pre = F, C_pos = C/F leaves L_1 unchanged and scales each higher harmonic by
    |F(w)| e^{j n angle F(w)}/F(jn w) (the reset element is homogeneous and sees F e)."""
    plant, cg, damping, tracking, shaping = parts
    F = _notch_pair()
    pos = cg.linear_part * tracking
    plain = rl.ResetLoop(plant, cg.reset_element, c_pos=pos, damping=damping, shaping=shaping)
    shaped = rl.ResetLoop(plant, cg.reset_element, c_pre=F, c_pos=pos / F, damping=damping,
                          shaping=shaping)
    assert_allclose(shaped.open_loop(W, 1), plain.open_loop(W, 1), rtol=1e-9)
    fw = F(1j * W)
    for n in (3, 5):
        factor = np.abs(fw) * np.exp(1j * n * np.angle(fw)) / F(1j * n * W)
        assert_allclose(shaped.sensitivity(W, n), plain.sensitivity(W, n) * factor,
                        rtol=1e-8)


def test_pseudo_sensitivity_rows_equal_the_describing_functions(parts):
    """Two routes: the Lur'e-form recursion of the pseudo-sensitivity and the direct
    S_er,n of :meth:`sensitivity`, on a loop with every block present."""
    plant, cg, damping, tracking, shaping = parts
    loop = rl.ResetLoop(plant, cg.reset_element.without_feedthrough(), c_pre=_notch_pair(),
                        c_par=cg.D_R * rl.lowpass(hz_to_rad(2000.0)),
                        c_pos=cg.linear_part * tracking / _notch_pair(), damping=damping,
                        shaping=shaping)
    w = W[::5]
    ps = loop.pseudo_sensitivity(w, n_harmonics=7)
    for row, n in zip(ps.S, ps.harmonics, strict=True):
        # different algebra for the same quantity: rounding of the two routes
        assert_allclose(row, loop.sensitivity(w, int(n)), rtol=1e-8, atol=1e-14)
    assert np.all(ps.harmonics_used == 4)


def test_pseudo_sensitivity_trigger_is_the_shaped_reset_input(parts):
    """The trigger's first harmonic is C_s C_pre S_er,1 (the reset element's input through C_s)."""
    plant, cg, damping, tracking, shaping = parts
    F = _notch_pair()
    loop = rl.ResetLoop(plant, cg, c_pre=F, c_pos=tracking / F, damping=damping,
                        shaping=shaping)
    w = W[::10]
    ps = loop.pseudo_sensitivity(w)
    assert_allclose(ps.trigger[0], shaping(1j * w) * F(1j * w) * loop.sensitivity(w),
                    rtol=1e-9)


def test_measured_data_equal_the_model_where_they_cover_the_harmonics(parts):
    """FRD of the plant on a harmonic grid f_k = k f_1: every n*omega of a grid point is a
    grid point, where the interpolation is exact, so the analysis equals the model's."""
    plant, cg, damping, tracking, shaping = parts
    w_data = hz_to_rad(0.5 * np.arange(1, 8001))  # 0.5 Hz .. 4 kHz
    frd = ct.frd(plant(1j * w_data), w_data)
    model = rl.ResetLoop(plant, cg, c_pos=tracking, damping=damping, shaping=shaping)
    with pytest.warns(UserWarning, match="plant is frequency-response data"):
        data = rl.ResetLoop(frd, cg, c_pos=tracking, damping=damping, shaping=shaping)
    assert data.frequency_range() == (w_data[0], w_data[-1])
    w = w_data[[1, 99, 399, 999, 1999, 4999]]  # 1, 50, 200, 500, 1000, 2500 Hz
    top = w_data[-1]
    for n in (1, 3):
        ok = n * w <= top
        # log-log interpolation at the nodes: exp(log(x)) round trips, 1e-12
        assert_allclose(data.sensitivity(w[ok], n), model.sensitivity(w[ok], n), rtol=1e-10)
    with pytest.raises(ValueError, match="outside the measured range"):
        data.sensitivity(w[-1:], 3)
    ps_d, ps_m = data.pseudo_sensitivity(w), model.pseudo_sensitivity(w)
    # orders 1..9 used where 9 w <= 4 kHz; 500 Hz: 1..7, 1000 Hz: 1, 3, 2500 Hz: 1
    assert ps_d.harmonics_used.tolist() == [5, 5, 5, 4, 2, 1]
    full = ps_d.harmonics_used == 5
    assert_allclose(ps_d.S[:, full], ps_m.S[:, full], rtol=1e-9, atol=1e-15)
    assert_allclose(ps_d.S[0], ps_m.S[0], rtol=1e-10)
    for i, used in enumerate(ps_d.harmonics_used):
        assert np.all(ps_d.S[used:, i] == 0)  # left out, not extrapolated
        assert_allclose(ps_d.S[:used, i], ps_m.S[:used, i], rtol=1e-9)


def test_theta_n_equals_the_frf_formula(parts):
    plant, cg, damping, tracking, shaping = parts
    F = _notch_pair()
    par = 0.1 * rl.lowpass(hz_to_rad(500.0))
    loop = rl.ResetLoop(plant, cg, c_pre=F, c_par=par, c_pos=tracking / F, damping=damping,
                        shaping=shaping)
    g = plant(1j * W)
    g_d = g / (1 + g * damping(1j * W))
    L = F(1j * W) * (cg.linear_part * tracking / F)(1j * W) * g_d
    expected = theta_from_frfs(L, cg.reset_element.base_linear(1j * W), cg.D_R,
                               par(1j * W), shaping(1j * W))
    assert_allclose(loop.theta_n(W), expected, atol=1e-9)


def test_reset_stability_verdict(parts):
    plant, cg, damping, tracking, shaping = parts
    loop = rl.ResetLoop(plant, cg, c_pos=tracking, damping=damping, shaping=shaping)
    v = loop.reset_stability(W)
    assert v.base_linear_stable is True
    assert_allclose(v.theta, loop.theta_n(W))
    assert v.spread == pytest.approx(v.theta_max - v.theta_min)
    # the published rule, read off the angles independently of the verdict's code
    t = loop.theta_n(W)
    sector = np.all((t > -np.pi / 2) & (t < np.pi)) or np.all((t > 0) & (t < 3 * np.pi / 2))
    assert v.certified == bool(t.max() - t.min() < np.pi and sector)
    with pytest.raises(ValueError, match="first-order"):
        rl.ResetLoop(plant, None, c_pos=tracking, damping=damping).theta_n(W)
    two = rl.ResetElement(np.diag([-100.0, -1000.0]), [[100.0], [1000.0]], [[1.0, -0.5]],
                          0.0, 0.0)  # a second-order element: no published condition
    assert two.n_states == 2
    with pytest.raises(ValueError, match="first-order"):
        rl.ResetLoop(plant, two, c_pos=tracking, damping=damping,
                     check_stability=False).theta_n(W)


def test_base_linear_closed_loop_matches_the_open_loop(parts):
    """The realisation assembled with every block against L_bl/(1 + L_bl) of the
    frequency-domain route."""
    plant, cg, damping, tracking, shaping = parts
    F = _notch_pair()
    loop = rl.ResetLoop(plant, cg, c_pre=F, c_par=0.2, c_pos=tracking / F, damping=damping,
                        shaping=shaping)
    T = loop.base_linear_closed_loop()
    L = loop.base_linear_open_loop(W)
    # a state space of ~20 states against direct evaluation: rounding of the realisation
    assert_allclose(T(1j * W).reshape(-1), L / (1 + L), rtol=1e-6)


def test_cglp_folds_its_linear_part_into_c_pos(parts):
    plant, cg, damping, tracking, _ = parts
    a = rl.ResetLoop(plant, cg, c_pos=tracking, damping=damping)
    b = rl.ResetLoop(plant, cg.reset_element, c_pos=cg.linear_part * tracking, damping=damping)
    assert_allclose(a.open_loop(W, 3), b.open_loop(W, 3), rtol=1e-12)
    c = rl.ResetLoop(plant, cg, damping=damping, check_stability=False)
    assert_allclose(c.c_pos(1j * W), cg.linear_part(1j * W), rtol=1e-12)


def test_static_gains_are_blocks(rational_plant):
    loop = rl.ResetLoop(rational_plant, rl.clegg(), c_pre=2.0, c_pos=0.5 * rl.lowpass(1e4),
                        check_stability=False)
    twin = rl.ResetLoop(rational_plant, rl.clegg(), c_pos=rl.lowpass(1e4), check_stability=False)
    # homogeneity of the reset element: a gain before it equals the same gain after it
    assert_allclose(loop.open_loop(W, 3), twin.open_loop(W, 3), rtol=1e-12)


@pytest.mark.parametrize("name", ["c_pre", "c_par", "c_pos", "shaping", "damping"])
def test_bad_blocks_are_named(rational_plant, name):
    with pytest.raises(TypeError, match=f"{name} must be a python-control SISO system"):
        rl.ResetLoop(rational_plant, rl.clegg(), **{name: "1/s"}, check_stability=False)
    with pytest.raises(ValueError, match=f"{name} must be finite"):
        rl.ResetLoop(rational_plant, rl.clegg(), **{name: np.inf}, check_stability=False)


def test_bad_reset_and_shaping_without_reset(rational_plant):
    with pytest.raises(TypeError, match="reset must be a ResetElement, a CgLp or None"):
        rl.ResetLoop(rational_plant, 3.0)
    with pytest.raises(ValueError, match="shaping needs a reset element"):
        rl.ResetLoop(rational_plant, None, shaping=rl.lowpass(100.0))


def test_measured_block_is_warned_about_and_not_checked(rational_plant):
    w = np.geomspace(1.0, 1e5, 400)
    pre = ct.frd(rl.lowpass(1e4)(1j * w), w)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        loop = rl.ResetLoop(rational_plant, rl.clegg(), c_pre=pre, c_pos=10.0)
    assert any("c_pre is frequency-response data" in str(c.message) for c in caught)
    # a grid spanning the crossover (10 rad/s) on the data's 1-1e5 rad/s
    assert loop.reset_stability(w[10:300]).base_linear_stable is None
    with pytest.raises(TypeError, match="c_pre"):
        loop.base_linear_closed_loop()


@pytest.mark.slow
def test_one_loop_evaluated_from_many_threads(parts):
    """The block-response memory is shared safely: the same answers from 8 threads at once."""
    from concurrent.futures import ThreadPoolExecutor

    plant, cg, damping, tracking, shaping = parts
    loop = rl.ResetLoop(plant, cg, c_pos=tracking, damping=damping, shaping=shaping)
    grids = [W * (1 + 1e-3 * k) for k in range(24)]  # more grids than the memory keeps
    expected = [loop.sensitivity(g, 3) for g in grids]
    with ThreadPoolExecutor(8) as pool:
        got = list(pool.map(lambda g: loop.sensitivity(g, 3), grids * 4))
    for a, b in zip(got, expected * 4, strict=True):
        assert_array_equal(a, b)
