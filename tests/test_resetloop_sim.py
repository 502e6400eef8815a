"""The sampled simulator on the general ResetLoop: the independent route (simulate, then
Fourier-analyse the steady state) for the frequency-domain analysis of the general structure
``e_r = C_pre e``, ``u_t = C_pos (R(e_r) + C_par e_r)``."""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import resetlab as rl
from resetlab.paper import paper_case
from resetlab.signals import coherent_window, fourier_coefficient, steady_window, whole_periods
from resetlab.units import hz_to_rad, mag_to_db, rad_to_deg

DT = 30e-6
SIGNALS = ("y", "e", "e_s", "u_r", "u")


@pytest.fixture(scope="module")
def case7(stand_in_plant):
    """Case 7 (damping, C_t with the CgLp's linear part, reset element, shaping filter)."""
    return paper_case(7, plant=stand_in_plant)


def _inputs(n: int = 40_000):
    t = np.arange(n) * DT
    r = np.sin(hz_to_rad(83.0) * t) + 0.4 * np.sin(hz_to_rad(310.0) * t) + 0.2 * (t > 0.3)
    d = 0.05 * np.sign(np.sin(hz_to_rad(13.0) * t))
    return r, dict(noise_std=1e-3, seed=5, disturbance=d)


# -- equivalences ------------------------------------------------------------------------------
@pytest.mark.slow
def test_resetloop_simulates_as_its_dualloop(case7):
    """(a) The same blocks as a ResetLoop and as a DualLoop: the same discrete loop, bit for bit."""
    G, R, C, Cd, Cs = case7.plant, case7.reset, case7.tracking, case7.damping, case7.shaping
    general = rl.ResetLoop(G, R, c_pos=C, damping=Cd, shaping=Cs)
    dual = rl.DualLoop(G, Cd, C, R, Cs)
    dg, dd = rl.discretise(general, DT), rl.discretise(dual, DT)
    for name in ("F", "G", "H", "J", "H_er", "J_er"):
        assert_array_equal(getattr(dg.matrices, name), getattr(dd.matrices, name), err_msg=name)
    assert dg.c_pre is None and dg.c_par is None and dg.matrices.reset_input_is_error
    r, kw = _inputs()
    a, b = rl.simulate(general, r, DT, **kw), rl.simulate(dual, r, DT, **kw)
    assert a.reset_indices.size > 100
    for name in SIGNALS + ("reset_indices",):
        assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    both = rl.simulate_many([general, dual], np.vstack([r, r]), DT)  # one call, two classes
    assert_array_equal(both[0].u, both[1].u)


def test_feedthrough_moved_into_c_par(case7):
    """(b) ``R`` with its ``D_R`` against ``R`` without it plus ``C_par = D_R`` (the toolbox's
    form): the same loop, so the same simulation to rounding."""
    G, R, C, Cd, Cs = case7.plant, case7.reset, case7.tracking, case7.damping, case7.shaping
    moved = rl.ResetLoop(G, R.without_feedthrough(), c_par=R.D_R, c_pos=C, damping=Cd,
                         shaping=Cs)
    r, kw = _inputs()
    a, b = rl.simulate(case7, r, DT, **kw), rl.simulate(moved, r, DT, **kw)
    assert_array_equal(a.reset_indices, b.reset_indices)
    # Tustin's D_d = D_R + (dt/2) C_R M^-1 B_R is split into its two terms, so u_r + D_R e_r is
    # summed in another order: a few ulps per step that the stable loop does not amplify
    # (observed 2e-15 of each signal's peak). atol 1e-12 of the peak: three decades above
    # rounding, nine below any physical effect (the reset instants are the same).
    for name in ("y", "e", "e_s", "u"):
        want = getattr(a, name)
        assert_allclose(getattr(b, name), want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
    assert_allclose(b.u_r + R.D_R * b.e, a.u_r, rtol=0, atol=1e-12 * np.max(np.abs(a.u_r)))


@pytest.mark.slow
@pytest.mark.parametrize("k", [3.7, -0.6])
def test_static_pre_filter_is_homogeneity(case7, k):
    """(c) ``C_pre = k``, ``C_pos = C/k``: a reset element is homogeneous, ``R(k e) = k R(e)``
    (the trigger ``C_s k e`` crosses zero where ``C_s e`` does, for either sign of ``k``), so
    the loop is unchanged. This checks that the jump uses the element's own input ``e_r``:
    with ``e`` in its place y moves by 1e-3 of its peak."""
    G, R, C, Cd, Cs = case7.plant, case7.reset, case7.tracking, case7.damping, case7.shaping
    scaled = rl.ResetLoop(G, R, c_pre=k, c_pos=C / k, damping=Cd, shaping=Cs)
    assert not rl.discretise(scaled, DT).matrices.reset_input_is_error
    r, kw = _inputs()
    a, b = rl.simulate(case7, r, DT, **kw), rl.simulate(scaled, r, DT, **kw)
    assert_array_equal(a.reset_indices, b.reset_indices)
    # k e, then C/k: rounding only (observed 1e-15 of the peak); atol as in the test above
    for name in ("y", "e", "u"):
        want = getattr(a, name)
        assert_allclose(getattr(b, name), want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
    for name in ("e_s", "u_r"):  # the reset element's signals scale with k
        want = k * getattr(a, name)
        assert_allclose(getattr(b, name), want, rtol=0, atol=1e-12 * np.max(np.abs(want)))


def _discrete_plant_pc(p) -> ct.StateSpace:
    """The discrete plant as python-control blocks: G_b z^-m + G_a z^-(m+1)."""
    def delay(k):
        return ct.tf([1.0], [1.0] + [0.0] * k, p.dt)

    col, row = p.gamma_a.reshape(-1, 1), p.c.reshape(1, -1)
    g_a = ct.ss(p.phi, col, row, 0.0, p.dt)
    g_b = ct.ss(p.phi, p.gamma_b.reshape(-1, 1), row, 0.0, p.dt)
    return ct.ss(g_b * delay(p.delay_samples) + g_a * delay(p.delay_samples + 1))


@pytest.mark.slow
def test_general_base_linear_loop_equals_python_control(case7):
    """With ``A_rho = I`` the element never changes state: the sampled loop with a dynamic
    ``C_pre``, ``C_par`` and ``C_pos`` is linear, and equals python-control's interconnection
    of the same discrete blocks (the assembly of every block and of ``e_r``)."""
    R = case7.reset
    frozen = rl.ResetElement(R.A_R, R.B_R, R.C_R, R.D_R, 1.0)
    pre = rl.lead_lag(hz_to_rad(80.0), hz_to_rad(400.0))
    loop = rl.ResetLoop(case7.plant, frozen, c_pre=pre, c_par=0.05 * rl.lowpass(hz_to_rad(500.0)),
                        c_pos=case7.tracking / pre, damping=case7.damping, shaping=case7.shaping)
    dl = rl.discretise(loop, DT)

    def named(sys, inp, out):
        s = ct.ss(sys)
        return ct.ss(s.A, s.B, s.C, s.D, s.dt, inputs=inp, outputs=out, name=f"{inp}-{out}")

    blocks = [named(_discrete_plant_pc(dl.plant), "u", "y"), named(dl.c_pre, "e", "e_r"),
              named(dl.shaping, "e_r", "e_s"), named(dl.reset_flow, "e_r", "u_r"),
              named(dl.c_par, "e_r", "u_p"), named(dl.c_pos, "v", "u_t"),
              named(dl.damping, "y_m", "u_d"),
              ct.summing_junction(["y", "n"], "y_m", name="meas"),
              ct.summing_junction(["r", "-y_m"], "e", name="err"),
              ct.summing_junction(["u_r", "u_p"], "v", name="sum"),
              ct.summing_junction(["u_t", "-u_d", "d"], "u", name="act")]
    pc = ct.interconnect(blocks, inputs=["r", "n", "d"], outputs=list(SIGNALS))
    r, kw = _inputs(4000)
    n = np.random.default_rng(kw["seed"]).normal(0.0, kw["noise_std"], (1, r.size))[0]
    res = rl.simulate(dl, r, **kw)
    ref = ct.forced_response(pc, res.t, np.vstack([r, n, kw["disturbance"]])).outputs
    # the same difference equations summed in another order: rounding (observed 1e-15 of
    # the peak), bounded as test_simulate's python-control comparisons
    for name, want in zip(SIGNALS, ref, strict=True):
        assert_allclose(getattr(res, name), want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)))
    assert res.reset_indices.size == 0


# -- the reset-control toolbox's free-mass example -----------------------------------------------
def _toolbox_loop(f_i2_hz: float, f_l_hz: float, shaped: bool = False) -> rl.ResetLoop:
    """The toolbox's example: a 1 kg free mass with a 0.5 ms delay; a PID loop-shaped for
    100 Hz crossover and 30 deg PM; an added PI (``w_i2``) whose phase lag at crossover a CgLp
    (lead corner ``w_l``, gamma = 0) gives back. As the toolbox builds it: the reset element
    without feedthrough, ``C_par = D_R``, ``C_pos`` the rest; ``shaped`` adds the
    nonlinearity-shaping pair ``C_pre = F``, ``F^-1`` in ``C_pos``."""
    s = ct.tf("s")
    plant = rl.DelayedPlant(ct.tf([1.0], [1.0, 0.0, 0.0]), 5e-4)
    w_bw = hz_to_rad(100.0)
    w_i = w_bw / 10
    p_bw = plant(np.array([1j * w_bw]))[0]
    ang_p = np.rad2deg(np.angle(p_bw))
    ang_p = ang_p - 360.0 if ang_p > 0 else ang_p  # the branch below 0: -198 deg
    phi_lead = np.deg2rad((-180.0 + 30.0) - ang_p + np.rad2deg(np.arctan(w_i / w_bw)))
    alpha = (1 - np.sin(phi_lead)) / (1 + np.sin(phi_lead))
    w_z, w_p = w_bw * np.sqrt(alpha), w_bw / np.sqrt(alpha)
    shape = (1 + w_i / s) * (1 + s / w_z) / (1 + s / w_p)
    c_pid = shape / abs(p_bw * shape(1j * w_bw))  # |P C_PID| = 1 at w_BW
    w_i2 = hz_to_rad(f_i2_hz)
    cg = rl.design_cglp(np.arctan(w_i2 / w_bw), w_bw, hz_to_rad(f_l_hz), gamma=0.0)
    c_pos = cg.linear_part * (1 + w_i2 / s) * c_pid
    c_pre = None
    if shaped:
        w_n, q1, q2 = hz_to_rad(27.5), 3.0, 2.0
        F = (s**2 / w_n**2 + s / (q1 * w_n) + 1) / (s**2 / w_n**2 + s / (q2 * w_n) + 1)
        c_pre, c_pos = F, c_pos / F
    return rl.ResetLoop(plant, cg.reset_element.without_feedthrough(), c_pre=c_pre,
                        c_par=cg.D_R, c_pos=c_pos)


def _steady_harmonics(loop, f_hz, orders=(1, 3), settle: float = 0.5):
    """Sine responses in steady state: the coherent frequencies [rad/s], the harmonics of ``e``
    per unit reference, ``(orders, frequencies)``, and the resets per period, over the last
    whole periods (at least 8 and 0.05 s) after ``settle`` seconds, all runs in one call."""
    w = hz_to_rad(np.asarray(f_hz, dtype=float))
    m = np.array([whole_periods(x, 8, 0.05) for x in w])
    wc, n_win = coherent_window(w, m, DT)
    n = int(np.ceil(settle / DT)) + int(n_win.max())
    t = np.arange(n) * DT
    runs = rl.simulate_many(loop, np.sin(wc[:, None] * t[None, :]), DT)
    h = np.zeros((len(orders), wc.size), dtype=complex)
    resets = np.zeros(wc.size)
    for j, (x, periods, res) in enumerate(zip(wc, m, runs, strict=True)):
        sl, _ = steady_window(n, DT, x, periods=int(periods))
        r1 = fourier_coefficient(res.r[sl], res.t[sl], x, 1)
        h[:, j] = [fourier_coefficient(res.e[sl], res.t[sl], x, k) / r1 for k in orders]
        resets[j] = np.count_nonzero(res.reset_indices >= sl.start) / periods
    return wc, h, resets


def _db_deg(q):
    return np.abs(mag_to_db(np.abs(q))), np.abs(rad_to_deg(np.angle(q)))


@pytest.mark.slow
@pytest.mark.parametrize("shaped", [False, True])
def test_toolbox_loop_discretised(shaped):
    """The discrete ``L_bl = C_pre (R_bl + C_par) C_pos G_d`` against the continuous one, and
    the base-linear closed-loop poles (``C_pre = F`` and ``F^-1`` in ``C_pos`` keep their
    cancelled pairs as stable states, in both)."""
    loop = _toolbox_loop(30.0, 50.0, shaped=shaped)
    dl = rl.discretise(loop, DT)
    w = hz_to_rad(np.geomspace(1.0, 1000.0, 2000))
    db, deg = _db_deg(dl.base_linear_open_loop(w) / loop.base_linear_open_loop(w))
    # measured 0.0103 dB / 0.045 deg up to 1 kHz (the plant's ZOH with tau - dt/2 and Tustin's
    # warping), with and without F: F's pair cancels in the discrete loop as it does here
    assert np.max(db) < 0.02 and np.max(deg) < 0.1
    assert np.max(np.abs(dl.closed_loop_poles())) < 1
    s_d = np.log(dl.closed_loop_poles().astype(complex)) / DT
    slow = [p for p in loop.closed_loop_poles() if abs(p) < 2000.0]  # below the Pade's poles
    assert len(slow) == (11 if shaped else 7)
    for p in slow:  # z = e^{p dt}: measured within 1.2e-4 relative (Tustin's warping at 1.1e3)
        assert np.min(np.abs(s_d - p)) < 1e-3 * abs(p)


@pytest.mark.slow
def test_toolbox_example_first_harmonic():
    """(d) Simulated first harmonic of ``e`` against ``S_er,1`` where the pseudo-sensitivity
    predicts two resets per period (here: from 1 Hz to 1 kHz, also with 41 harmonics)."""
    loop = _toolbox_loop(15.0, 70.0)
    m = loop.margins(hz_to_rad(np.geomspace(1.0, 2000.0, 3000)))
    assert rl.units.rad_to_hz(m.omega_b) == pytest.approx(102.3, abs=0.1)  # PI + CgLp: +2 Hz
    assert rad_to_deg(m.phase_margin) == pytest.approx(30.0, abs=0.1)  # the CgLp gives it back
    scan = hz_to_rad(np.geomspace(1.0, 1000.0, 60))
    for n_harmonics in (9, 41):
        ps = loop.pseudo_sensitivity(scan, n_harmonics, samples_per_period=1024)
        assert_array_equal(ps.resets_per_period, 2)
    f = [2, 5, 10, 20, 30, 35, 40, 45, 50, 60, 70, 100, 150, 200, 300, 500, 800]
    wc, h, resets = _steady_harmonics(loop, f)
    assert_array_equal(loop.pseudo_sensitivity(wc).resets_per_period, 2)
    assert_array_equal(resets, 2.0)
    db, deg = _db_deg(h[0] / loop.sensitivity(wc, 1))
    # the acceptance bound; measured: at most 0.17 dB (35 Hz) and 2.1 deg (40-45 Hz),
    # where the third harmonic of e is largest (the HOSIDF assumes a sinusoidal e_r); sampling
    # adds < 0.01 dB (dt/3 gives the same numbers)
    assert np.max(db) < 0.25 and np.max(deg) < 3.0


@pytest.mark.slow
def test_toolbox_nonlinearity_shaping():
    """(e) The toolbox's "aggressive" design (``w_i2`` 30 Hz, ``w_l`` 50 Hz) with its
    nonlinearity-shaping pair ``C_pre = F``, ``F^-1`` in ``C_pos`` against the same design
    without it: in the frequency domain and in simulation."""
    plain, shaped = _toolbox_loop(30.0, 50.0), _toolbox_loop(30.0, 50.0, shaped=True)
    F = shaped.c_pre
    # frequency domain: complementary filters leave L_1 (and so S_er,1) unchanged; the higher
    # harmonics change by |F(jw)| e^{3j angle F(jw)}/F(3jw) (the reset element sees F e, and
    # its third harmonic passes F^-1 at 3w). Only rounding differs (observed 1e-15).
    w = hz_to_rad(np.geomspace(1.0, 1000.0, 400))
    assert_allclose(shaped.open_loop(w, 1), plain.open_loop(w, 1), rtol=1e-10)
    f1, f3 = F(1j * w), F(3j * w)
    assert_allclose(shaped.sensitivity(w, 3) / plain.sensitivity(w, 3),
                    np.abs(f1) * np.exp(3j * np.angle(f1)) / f3, rtol=1e-10)
    f = [45, 50, 55, 60, 70, 80, 90, 100, 130, 160, 200, 300]
    wc, h_f, n_f = _steady_harmonics(shaped, f)
    _, h_0, n_0 = _steady_harmonics(plain, f)
    assert_array_equal(shaped.pseudo_sensitivity(wc).resets_per_period, 2)
    assert_array_equal(n_f, 2.0)
    assert_array_equal(n_0, 2.0)
    s1, s3 = shaped.sensitivity(wc, 1), shaped.sensitivity(wc, 3)
    near_sine = np.abs(s3 / s1) < 0.1  # the HOSIDF's own third harmonic below 10 % (>= 80 Hz)
    assert 6 <= np.count_nonzero(near_sine) < wc.size
    db1, deg1 = _db_deg(h_f[0] / s1)
    db3, deg3 = _db_deg(h_f[1] / s3)
    # measured where e is nearly sinusoidal: first harmonic within 0.21 dB / 0.8 deg (the
    # issue's 0.25 dB / 3 deg holds), third within 0.11 dB / 2.6 deg: its phase is three times
    # as sensitive to the reset instants as the first's, hence 0.5 dB / 5 deg.
    assert np.max(db1[near_sine]) < 0.25 and np.max(deg1[near_sine]) < 3.0
    assert np.max(db3[near_sine]) < 0.5 and np.max(deg3[near_sine]) < 5.0
    # 45-70 Hz: e carries 12-29 % third harmonic, which moves the reset instants off those of
    # the first harmonic that the describing function assumes: measured up to 0.65 dB and
    # 8.1 deg (45 Hz) in the first harmonic, the same with dt/3 (not the sampling); the third
    # harmonic is then off by up to 2.2 dB / 29 deg (not asserted)
    assert np.max(db1) < 1.0 and np.max(deg1) < 10.0
    # simulation: the first harmonic is (nearly) the one without F, as L_1 is; not exactly,
    # as F moves the reset instants through the harmonics of e (measured 0.005 dB, 0.10 deg)
    db, deg = _db_deg(h_f[0] / h_0[0])
    assert np.max(db) < 0.05 and np.max(deg) < 0.5
    # and F changes the third harmonic (by 0.1-5 % here) as the frequency domain says it does
    # (measured within 0.014 dB, 0.23 deg: the HOSIDF's own error cancels in the ratio)
    db, deg = _db_deg((h_f[1] / h_0[1]) / (s3 / plain.sensitivity(wc, 3)))
    assert np.max(db) < 0.05 and np.max(deg) < 1.0


@pytest.mark.slow
def test_toolbox_multiple_resets_against_prediction():
    """(e) Where the pseudo-sensitivity predicts more than two resets (12-31 Hz: six), the
    simulation has six. Measured, not asserted: at 5-10 Hz the simulation has six where the
    default nine harmonics predict two (41 harmonics predict six: |S_er,n| grows like
    (n omega)^4 up to crossover, so high orders matter), and at 35-40 Hz six where the
    pseudo-sensitivity predicts two with any number of harmonics (|E_3/E_1| = 0.34-0.37
    there; the first harmonic is then 1.0-1.3 dB above S_er,1). At 12-25 Hz, six resets and
    all, the first harmonic is within 0.05 dB / 2.7 deg of S_er,1."""
    loop = _toolbox_loop(30.0, 50.0, shaped=True)
    f = [5, 8, 10, 12, 15, 18, 20, 25, 30]
    wc, _, resets = _steady_harmonics(loop, f, orders=(1,))
    ps = loop.pseudo_sensitivity(wc)
    many = ps.resets_per_period > 2
    assert_array_equal(many, np.array(f) >= 12)
    assert_array_equal(resets[many], ps.resets_per_period[many])
    assert_array_equal(resets, 6.0)
    wide = loop.pseudo_sensitivity(wc, n_harmonics=41, samples_per_period=1024)
    assert_array_equal(wide.resets_per_period, resets)  # enough harmonics: all six


def test_experiment_measures_a_resetloop():
    """resetlab.experiment takes a ResetLoop like a DualLoop (the toolbox loop at 200 Hz)."""
    loop = _toolbox_loop(15.0, 70.0)
    (m,) = rl.measure_responses(loop, [hz_to_rad(200.0)], dt=DT)
    assert m.has_reset and m.resets_per_period[0] == 2.0
    db, deg = _db_deg(m.S / loop.sensitivity(m.omega, 1))
    assert db[0] < 0.25 and deg[0] < 3.0  # as the first-harmonic test


# -- bad input ------------------------------------------------------------------------------------
def test_measured_data_refused_naming_the_block(case7):
    """(f) A block of measured frequency-response data has no realisation to sample."""
    w = hz_to_rad(np.geomspace(1.0, 5000.0, 200))
    G, R, C = case7.plant, case7.reset, case7.tracking
    data = ct.frd(C(1j * w), w)
    for kwargs, name in ((dict(c_pre=ct.frd(np.ones(w.size), w), c_pos=C), "c_pre"),
                         (dict(c_par=ct.frd(0.1 * np.ones(w.size), w), c_pos=C), "c_par"),
                         (dict(c_pos=data), "c_pos"),
                         (dict(c_pos=C, damping=ct.frd(case7.damping(1j * w), w)), "damping")):
        loop = rl.ResetLoop(G, R, check_stability=False, **kwargs)
        with pytest.raises(TypeError, match=f"^{name} is measured frequency-response data"):
            rl.discretise(loop, DT)
        with pytest.raises(TypeError, match=f"^{name} is measured"):  # the run functions too
            rl.simulate(loop, np.zeros(10), DT)
    dual = rl.DualLoop(G, case7.damping, data, R, check_stability=False)
    with pytest.raises(TypeError, match=r"^tracking \(c_pos\) is measured"):
        rl.discretise(dual, DT)
    plant = rl.DualLoop(ct.frd(G(1j * w), w), None, C, R, check_stability=False)
    with pytest.raises(TypeError, match="^plant is measured"):
        rl.discretise(plant, DT)
    with pytest.raises(TypeError, match=r"loop must be a ResetLoop \(DualLoop included\); got"):
        rl.discretise(C, DT)
