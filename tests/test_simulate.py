"""Hybrid simulation: python-control equivalence, reset instants, HOSIDF agreement, errors."""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import resetlab as rl
from resetlab.paper import load_stage, paper_case
from resetlab.sim import DiscretePlant
from resetlab.sim.discrete import discretise_reset_element
from resetlab.sim.run import simulate_runs
from resetlab.units import hz_to_rad, rad_to_deg

DT = 30e-6


@pytest.fixture(scope="module")
def plant(stand_in_plant):
    """The P-621-like stand-in of conftest.py (independent of the calibrated plant)."""
    return stand_in_plant


@pytest.fixture(scope="module")
def cases(plant):
    """Paper cases 1..7 around the test plant, with their discretisations."""
    loops = {k: paper_case(k, plant=plant) for k in range(1, 8)}
    return {k: (lp, rl.discretise(lp, DT)) for k, lp in loops.items()}


# -- 1. the linear loop against python-control --------------------------------------------
def _pc_plant(p: DiscretePlant) -> ct.StateSpace:
    """The discrete plant with its delay as python-control blocks: G_b z^-m + G_a z^-(m+1)."""
    def delay(k):
        return ct.tf([1.0], [1.0] + [0.0] * k, p.dt)

    col, row = (lambda v: v.reshape(-1, 1)), p.c.reshape(1, -1)
    g_a = ct.ss(p.phi, col(p.gamma_a), row, 0.0, p.dt)
    g_b = ct.ss(p.phi, col(p.gamma_b), row, 0.0, p.dt)
    return ct.ss(g_b * delay(p.delay_samples) + g_a * delay(p.delay_samples + 1))


def _named(sys, inp, out, name):
    s = ct.ss(sys)
    return ct.ss(s.A, s.B, s.C, s.D, s.dt, inputs=inp, outputs=out, name=name)


def _pc_closed_loop(dl) -> ct.InterconnectedSystem:
    """Fig. 2 with the same discrete blocks, interconnected by python-control."""
    blocks = [
        _named(_pc_plant(dl.plant), "u", "y", "P"),
        _named(dl.tracking, "u_r", "u_t", "Ct"),
        _named(dl.damping, "y_m", "u_d", "Cd"),
        ct.summing_junction(["y", "n"], "y_m", name="meas"),
        ct.summing_junction(["r", "-y_m"], "e", name="err"),
        ct.summing_junction(["u_t", "-u_d", "d"], "u", name="act"),
    ]
    if dl.reset_flow is None:
        blocks.append(ct.summing_junction(["e"], "u_r", name="R"))
        outputs = ["y", "e", "u"]
    else:
        blocks += [_named(dl.reset_flow, "e", "u_r", "R"), _named(dl.shaping, "e", "e_s", "Cs")]
        outputs = ["y", "e", "u", "u_r", "e_s"]
    return ct.interconnect(blocks, inputs=["r", "n", "d"], outputs=outputs)


def _pc_inputs(n_steps, noise_std, seed):
    t = np.arange(n_steps) * DT
    r = np.sin(hz_to_rad(83.0) * t) + 0.3 * (t > 0.02)
    d = 0.05 * np.sign(np.sin(hz_to_rad(37.0) * t))
    # simulate()'s documented noise: default_rng(seed).normal(0, noise_std, reference.shape)
    n = np.random.default_rng(seed).normal(0.0, noise_std, size=(1, n_steps))[0]
    return t, r, n, d


@pytest.mark.slow
def test_linear_loop_equals_python_control(cases):
    loop, dl = cases[1]
    t, r, n, d = _pc_inputs(4000, 1e-3, 7)
    res = rl.simulate(loop, r, DT, noise_std=1e-3, disturbance=d, seed=7)
    ref = ct.forced_response(_pc_closed_loop(dl), t, np.vstack([r, n, d])).outputs
    # Same discrete blocks, same difference equations; the two routes only sum the products
    # in another order, so they agree to rounding (observed 1e-15 of the peak); rtol 1e-9 with
    # an atol of 1e-9 of the signal's peak (relative error is meaningless at its zeros).
    for got, want in zip((res.y, res.e, res.u), ref, strict=True):
        assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)))


@pytest.mark.slow
def test_base_linear_reset_loop_equals_python_control(cases, plant):
    # A_rho = I: the element never changes state, so the loop is its base-linear loop
    # (reset flow and shaping filter Tustin-discretised) and never records a reset.
    loop7, _ = cases[7]
    R = loop7.reset
    frozen = rl.ResetElement(R.A_R, R.B_R, R.C_R, R.D_R, 1.0)
    loop = rl.DualLoop(plant, loop7.damping, loop7.tracking, frozen, loop7.shaping)
    dl = rl.discretise(loop, DT)
    t, r, n, d = _pc_inputs(4000, 0.0, None)
    res = rl.simulate(dl, r, DT, disturbance=d)
    ref = ct.forced_response(_pc_closed_loop(dl), t, np.vstack([r, 0 * n, d])).outputs
    for got, want in zip((res.y, res.e, res.u, res.u_r, res.e_s), ref, strict=True):
        assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)))  # as above
    assert res.reset_indices.size == 0


def test_discrete_frequency_response_residual(cases, plant):
    # Residual of the loop as simulated against the continuous analysis (module docstring).
    loop, dl = cases[7]
    for f_max_hz, db_max, deg_max in ((1000.0, 0.01, 0.1), (3000.0, 6.5, 65.0)):
        w = hz_to_rad(np.geomspace(1.0, f_max_hz, 3000))
        q = dl.base_linear_open_loop(w) / loop.base_linear_open_loop(w)
        # measured: 0.0065 dB / 0.070 deg up to 1 kHz; 6.1 dB / 64 deg up to 3 kHz, at the
        # 2582 Hz notch of C_t that Tustin's warping moves to about 2531 Hz
        assert np.max(np.abs(rl.units.mag_to_db(np.abs(q)))) < db_max
        assert np.max(np.abs(rad_to_deg(np.angle(q)))) < deg_max
    # the plant alone (ZOH, delay tau - dt/2): measured 0.12 dB (the hold's sinc), 0.020 deg
    w = hz_to_rad(np.geomspace(1.0, 3000.0, 3000))
    g = dl.plant.frequency_response(w) / plant.frequency_response(w)
    assert np.max(np.abs(rl.units.mag_to_db(np.abs(g)))) < 0.13
    assert np.max(np.abs(rad_to_deg(np.angle(g)))) < 0.025
    assert dl.plant.delay == pytest.approx(150e-6 - DT / 2, rel=1e-12)
    assert np.all(np.abs(dl.closed_loop_poles()) < 1)


def test_tustin_state_meaning():
    # scipy's bilinear formulas: A_d = M^-1 (I + dt/2 A), B_d = dt M^-1 B, M = I - dt/2 A
    R = rl.ResetElement([[-300.0, 40.0], [-20.0, -900.0]], [1.0, 2.0], [[3.0, -1.0]], 0.4,
                        np.diag([0.0, 0.5]))
    flow = ct.sample_system(R.base_linear, DT, method="tustin")
    M = np.eye(2) - DT / 2 * R.A_R
    assert_allclose(flow.A, np.linalg.solve(M, np.eye(2) + DT / 2 * R.A_R), rtol=1e-13)
    assert_allclose(flow.B, DT * np.linalg.solve(M, R.B_R), rtol=1e-13)
    assert_allclose(flow.C, np.linalg.solve(M.T, R.C_R.T).T, rtol=1e-13)
    assert_allclose(flow.D, R.D_R + DT / 2 * flow.C @ R.B_R, rtol=1e-13)
    # so x = M^-1 x_d + (B_d/2) e; a full reset (A_rho = 0) of that x leaves u_r = D_R e
    full = rl.ResetElement(R.A_R, R.B_R, R.C_R, R.D_R, 0.0)
    res = rl.simulate_reset_element(full, np.sin(hz_to_rad(61.0) * np.arange(3000) * DT), DT)
    assert res.reset_indices.size == 10
    i = res.reset_indices
    assert_allclose(res.u_r[i], R.D_R * res.e[i], rtol=1e-9, atol=1e-12)


# -- 2. reset instants against analytic zero crossings --------------------------------------
def test_reset_instants_at_first_sample_after_crossing(cases):
    cg = cases[7][0].reset
    w = hz_to_rad(123.4)  # crossings j pi/w never closer than 1e-8 s to a sample
    k = np.arange(8000)
    res = rl.simulate_reset_element(cg, np.sin(w * k * DT), DT)
    t_cross = np.arange(1, int(w * k[-1] * DT / np.pi) + 1) * np.pi / w
    assert np.min(np.abs(t_cross / DT - np.round(t_cross / DT))) * DT > 1e-8
    assert_array_equal(res.reset_indices, np.floor(t_cross / DT).astype(int) + 1)
    assert_allclose(res.reset_times, res.t[res.reset_indices])
    # gamma = 0 and the reset acts on the continuous state: right after it u_r = D_R e
    i = res.reset_indices
    assert_allclose(res.u_r[i], cg.D_R * res.e[i], rtol=1e-9, atol=1e-12)
    assert rl.mean_resets_per_period(res, w, settle_periods=1) == 2.0


def test_reset_instants_with_shaped_trigger(cases):
    cg = cases[7][0].reset
    shaping = rl.lead_lag(hz_to_rad(80.0), hz_to_rad(400.0))
    w = hz_to_rad(97.3)
    k = np.arange(10000)
    res = rl.simulate_reset_element(cg, np.sin(w * k * DT), DT, shaping=shaping)
    # steady state of the Tustin filter: e_s[k] = |C| sin(w k dt + phi) at the samples
    phi = float(np.angle(ct.sample_system(shaping, DT, "tustin")(np.exp(1j * w * DT))))
    t_cross = (np.arange(1, int(w * k[-1] * DT / np.pi) + 2) * np.pi - phi) / w
    t_cross = t_cross[(t_cross > 0.03) & (t_cross < k[-1] * DT)]  # filter transient gone
    got = res.reset_indices[res.reset_times > 0.03]
    assert_array_equal(got, np.floor(t_cross / DT).astype(int) + 1)


def test_exact_zero_carries_sign_and_no_change_no_reset():
    R = rl.clegg()
    res = rl.simulate_reset_element(R, [1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0, 1.0, 0.0, 1.0], DT)
    assert_array_equal(res.reset_indices, [2, 6])  # + 0 - and - 0 +; + 0 + is no crossing
    assert rl.simulate_reset_element(rl.ResetElement(-5.0, 1.0, 1.0, 0.0, 1.0),
                                     np.sin(np.arange(500) * 0.1), DT).reset_indices.size == 0


# -- 3. against the HOSIDF prediction where two resets per period occur ---------------------
@pytest.mark.parametrize("k", [3, 7])
def test_first_harmonic_matches_hosidf(cases, k):
    loop, dl = cases[k]
    periods = np.array([400, 200, 100])  # samples per period: 83.3, 166.7, 333.3 Hz
    w = hz_to_rad(1.0 / (periods * DT))
    refs = np.vstack([rl.sine_reference(x, 1.0, 0.4, DT)[1] for x in w])
    for x, res in zip(w, rl.simulate_many(dl, refs, DT), strict=True):
        assert rl.mean_resets_per_period(res, x, settle_periods=10) == 2.0
        s_sim = (rl.harmonic(res, x, signal="e", settle_periods=10)
                 / rl.harmonic(res, x, signal="r", settle_periods=10))
        ratio = s_sim / loop.sensitivity([x])[0]
        # measured (test plant): Case 3 within 0.08 dB / 1.1 deg, Case 7 within 0.29 dB /
        # 3.1 deg at these frequencies (the HOSIDF assumes a sinusoidal e; sampling adds
        # < 0.01 dB)
        assert abs(rl.units.mag_to_db(abs(ratio))) < 0.5
        assert abs(rad_to_deg(np.angle(ratio))) < 5.0


# -- 4. divergence, bad inputs, noise -----------------------------------------------------------
def test_divergence_raises_with_step(cases, plant):
    loop1 = cases[1][0]
    bad = rl.DualLoop(plant, loop1.damping, 30.0 * loop1.tracking, check_stability=False)
    assert np.max(np.abs(rl.discretise(bad, DT).closed_loop_poles())) > 1
    with pytest.raises(rl.SimulationDivergedError, match=r"at step \d+ .*max \|state\|") as info:
        rl.simulate(bad, np.ones(20000), DT)
    assert 0 < info.value.step < 20000 and info.value.norm > 1e12


def test_bad_inputs(cases):
    loop, dl = cases[2]
    r = np.zeros(100)
    with pytest.raises(ValueError, match="reference must be 1-D"):
        rl.simulate(loop, np.zeros((2, 100)))
    with pytest.raises(ValueError, match="reference must be finite; got nan"):
        rl.simulate(loop, np.r_[r, np.nan])
    with pytest.raises(ValueError, match="at least 2 samples"):
        rl.simulate(loop, [1.0])
    for dt in (0.0, -1e-5, np.inf):
        with pytest.raises(ValueError, match="dt must be"):
            rl.simulate(loop, r, dt)
    with pytest.raises(TypeError, match=r"loop must be a ResetLoop \(DualLoop included\) or a "
                                        "DiscreteLoop; got Tran"):
        rl.simulate(loop.tracking, r)
    with pytest.raises(ValueError, match=r"dt=1e-05 s does not match .* \(dt=3e-05 s\)"):
        rl.simulate(dl, r, 1e-5)
    with pytest.raises(ValueError, match="disturbance must have"):
        rl.simulate(dl, r, disturbance=np.zeros(99))
    with pytest.raises(ValueError, match="noise_std must be >= 0"):
        rl.simulate(dl, r, noise_std=-1.0)
    with pytest.raises(ValueError, match="references must be 2-D"):
        rl.simulate_many(dl, r)
    with pytest.raises(ValueError, match="sequence of 3 loops"):
        rl.simulate_many([dl, dl], np.zeros((3, 100)))
    with pytest.raises(ValueError, match="no whole period"):
        rl.mean_resets_per_period(rl.simulate(dl, r), hz_to_rad(10.0))
    with pytest.raises(ValueError, match="signal must be one of"):
        rl.harmonic(rl.simulate(dl, r), 100.0, signal="x")


def test_linear_loop_has_no_reset_statistics(cases):
    res = rl.simulate(cases[1][1], rl.sine_reference(hz_to_rad(50.0), 1.0, 0.2, DT)[1])
    assert not res.has_reset and res.reset_times.size == 0
    assert_array_equal(res.u_r, res.e)  # R = 1
    with pytest.raises(ValueError, match=r"linear loop \(reset=None\)"):
        rl.mean_resets_per_period(res, hz_to_rad(50.0))


def test_bad_plants(cases, plant):
    loop = cases[1][0]
    with pytest.raises(ValueError, match=r"shorter than dt/2"):
        rl.discretise(rl.DualLoop(plant.with_parameters(delay=10e-6), loop.damping,
                                  loop.tracking, check_stability=False), DT)
    proper = ct.tf([1.0, 1e3], [1.0, 2e3])
    with pytest.raises(ValueError, match="strictly proper"):
        rl.discretise(rl.DualLoop(proper, None, ct.tf([1.0], [1.0]), check_stability=False), DT)


def test_plant_zoh_and_whole_sample_delay(plant):
    # a python-control plant has no delay: its discrete plant is python-control's own ZOH
    g = ct.tf([4e6], [1.0, 400.0, 4e6])
    dl = rl.discretise(rl.DualLoop(g, None, rl.pi_controller(0.3, 100.0)), DT)
    w = hz_to_rad(np.geomspace(1.0, 3000.0, 50))
    zoh = ct.sample_system(g, DT, method="zoh")
    assert dl.plant.delay == 0.0 and dl.plant.n_buffer == 0
    assert_allclose(dl.plant.frequency_response(w), zoh(np.exp(1j * w * DT)), rtol=1e-10)
    # tau - dt/2 = 2 dt exactly: two buffer samples, no fractional part (gamma_a = 0)
    p2 = plant.with_parameters(delay=2.5 * DT)
    d2 = rl.discretise(rl.DualLoop(p2, None, ct.tf([1.0], [1.0]), check_stability=False),
                       DT).plant
    assert (d2.delay_samples, d2.n_buffer) == (2, 2) and not np.any(d2.gamma_a)
    # reference: python-control's ZOH of a modal realisation (second-order sections in
    # parallel, lag in series); the companion form of p2.undelayed() sampled as it is would be
    # off by 5e-8 (its conditioning), the balanced route used by discretise() by 2e-14
    modal = None
    for m in p2.modes:
        sec = ct.ss([[0.0, 1.0], [-m.omega**2, -2 * m.zeta * m.omega]],
                    [[0.0], [m.residue * m.omega**2]], [[1.0, 0.0]], 0.0)
        modal = sec if modal is None else ct.parallel(modal, sec)
    lag = ct.ss(-p2.omega_lag, p2.omega_lag, 1.0, 0.0)
    zoh2 = ct.sample_system(p2.gain * ct.series(lag, modal), DT, method="zoh")
    z = np.exp(1j * w * DT)
    assert_allclose(d2.frequency_response(w), zoh2(z) * z**-2, rtol=1e-12)


def test_seeded_noise_and_many_runs(cases):
    loop, dl = cases[7]
    t, r = rl.sine_reference(hz_to_rad(50.0), 1.0, 0.1, DT)
    a = rl.simulate(dl, r, noise_std=1e-3, seed=3)
    b = rl.simulate(loop, r, DT, noise_std=1e-3, seed=3)  # discretised again: same numbers
    c = rl.simulate(dl, r, noise_std=1e-3, seed=4)
    assert_array_equal(a.y, b.y)
    assert not np.array_equal(a.y, c.y)
    clean = rl.simulate(dl, r)
    many = rl.simulate_many([dl, cases[1][1]], np.vstack([r, r]))
    assert_array_equal(many[0].e, clean.e)  # the same kernel, run by run
    assert_array_equal(many[1].y, rl.simulate(cases[1][1], r).y)
    assert many[0].has_reset and not many[1].has_reset


def test_references():
    w = hz_to_rad(50.0)
    t, tri = rl.triangle_reference(w, 2.0, 0.1, DT)  # 5 periods of 666.7 samples
    assert t[1] == DT and tri[0] == 0.0 and tri[1] > 0
    assert_allclose(tri.max(), 2.0, rtol=1e-3)  # peak between samples
    assert_allclose(np.mean(tri[: 2000]), 0.0, atol=2e-3)  # 3 whole periods
    t, s = rl.sine_reference(w, 2.0, 0.1, DT, phase=0.5)
    assert_allclose(s, 2.0 * np.sin(w * t + 0.5), rtol=1e-15)
    with pytest.raises(ValueError, match="omega must be > 0"):
        rl.sine_reference(-1.0, 1.0, 0.1, DT)
    with pytest.raises(ValueError, match="below the Nyquist"):
        rl.sine_reference(hz_to_rad(1000.0), 1.0, 0.1, 2e-3)


# -- 5. the calibrated paper plant ------------------------------------------------------------
@pytest.mark.slow
def test_paper_cases_converge_with_calibrated_plant():
    plant = load_stage()  # package data: always there (a missing file is a failure, not a skip)
    loops = [paper_case(k, plant=plant) for k in range(1, 8)]
    w = hz_to_rad(50.0)
    t, r = rl.sine_reference(w, 1.0, 1.0, DT)
    for k, res in enumerate(rl.simulate_many(loops, np.vstack([r] * 7), DT), start=1):
        late = np.abs(res.e[t > 0.5])
        assert np.all(np.isfinite(res.y)), f"Case {k}"
        assert late.max() < 0.5, f"Case {k}: steady error {late.max():.3g} of a unit sine"


# -- 6. the generated kernel against today's (benchmarks/reference_kernel.py) -----------------
def _reference_kernel():
    """The kernel before issue 9, kept verbatim in benchmarks/ as the reference."""
    import importlib.util
    import sys
    from pathlib import Path

    name = "reference_kernel"  # as benchmarks/ imports it (one numba cache)
    if name not in sys.modules:  # registered first: numba's cache finds it by its name
        path = Path(__file__).resolve().parents[1] / "benchmarks" / "reference_kernel.py"
        spec = importlib.util.spec_from_file_location(name, path)
        sys.modules[name] = module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    return sys.modules[name]


def _reset_element_loop(reset, shaping=None):
    """The DiscreteLoop simulate_reset_element builds (a reset element alone, open loop)."""
    return discretise_reset_element(reset, shaping, DT)


def _assert_same_run(res, ref):
    """Every output equal, bit for bit (the generated code keeps the order of the previous
    kernel's sums), and the same reset instants."""
    for name in ("y", "e", "e_s", "u_r", "u"):
        assert_array_equal(getattr(res, name), ref[name], err_msg=name)
    assert_array_equal(res.reset_indices, ref["reset_indices"])


@pytest.mark.slow
@pytest.mark.parametrize("which", ["case 7", "case 1", "reset element"])
def test_kernel_equals_the_previous_kernel(which):
    """Case 7 and Case 1 (no reset) on the calibrated plant, with noise and a disturbance,
    and a reset element alone (gamma = 0.3, shaped trigger): the same outputs and resets."""
    ref_kernel = _reference_kernel()
    n = 60_000
    t = np.arange(n) * DT
    r = np.sin(hz_to_rad(47.0) * t) + 0.4 * np.sin(hz_to_rad(310.0) * t) + 0.2 * (t > 0.3)
    if which == "reset element":
        R = rl.ResetElement(-hz_to_rad(150.0), hz_to_rad(150.0), 1.0, 0.4, 0.3)
        shaping = rl.lead_lag(hz_to_rad(80.0), hz_to_rad(400.0))
        res = rl.simulate_reset_element(R, r, DT, shaping=shaping)
        ref = ref_kernel.simulate_reference(_reset_element_loop(R, shaping).matrices, r)
        assert res.reset_indices.size > 100
    else:
        dl = rl.discretise(paper_case(7 if which == "case 7" else 1), DT)
        noise = np.random.default_rng(5).normal(0.0, 1e-3, (1, n))
        d = 0.05 * np.sign(np.sin(hz_to_rad(13.0) * t))
        res = rl.simulate(dl, r, noise_std=1e-3, seed=5, disturbance=d)
        ref = ref_kernel.simulate_reference(dl.matrices, r, noise[0], d)
        clean = rl.simulate(dl, r)
        _assert_same_run(clean, ref_kernel.simulate_reference(dl.matrices, r))
        assert (clean.reset_indices.size > 100) == (which == "case 7")
    _assert_same_run(res, ref)


@pytest.mark.parametrize("gain", [30.0, 300.0])
def test_divergence_step_is_exact(cases, plant, gain):
    """Checked every 64 steps, the failing step and magnitude are still those of a check at
    every step (today's kernel): replayed from the last good check."""
    loop1 = cases[1][0]
    bad = rl.DualLoop(plant, loop1.damping, gain * loop1.tracking, check_stability=False)
    dl = rl.discretise(bad, DT)
    r = np.ones(20000)
    step, norm = _reference_kernel().simulate_reference(dl.matrices, r)["fail"]
    assert step > 0 and step % rl.sim.kernel.CHECK_EVERY != rl.sim.kernel.CHECK_EVERY - 1
    with pytest.raises(rl.SimulationDivergedError) as info:
        rl.simulate(dl, r)
    assert (info.value.step, info.value.norm) == (step, norm)
    with pytest.raises(rl.SimulationDivergedError) as info:  # the run of a batch is named
        rl.simulate_many([cases[1][1], dl], np.vstack([r, r]))
    assert (info.value.run, info.value.step) == (1, step)


@pytest.mark.slow
def test_threads_and_ragged_runs_equal_single_runs(cases):
    """Many runs (spread over threads) and runs of different lengths in one kernel call give
    exactly the runs simulated one by one."""
    dls = [cases[k][1] for k in (1, 4, 7)]
    refs = np.vstack([np.sin(hz_to_rad(f) * np.arange(30000) * DT) for f in (40.0, 90.0, 170.0,
                                                                          260.0)] * 3)
    many = rl.simulate_many([dls[i // 4] for i in range(12)], refs)
    for i, res in enumerate(many):
        one = rl.simulate(dls[i // 4], refs[i])
        assert_array_equal(res.u, one.u)
        assert_array_equal(res.reset_indices, one.reset_indices)
    lengths = [30000, 7000, 12345, 2]
    ragged = simulate_runs(dls, [2, 0, 1, 2], [refs[i, :n] for i, n in enumerate(lengths)])
    for (i, n), res in zip(enumerate(lengths), ragged, strict=True):
        one = rl.simulate(dls[[2, 0, 1, 2][i]], refs[i, :n])
        assert res.t.size == n
        assert_array_equal(res.e, one.e)
        assert_array_equal(res.reset_times, one.reset_times)


def test_one_pattern_one_function(cases, plant):
    """Loops of one sparsity pattern share one compiled function (their values differ), and
    its generated source lives in the cache folder."""
    from resetlab.sim import kernel

    p5, p4 = kernel.pack(cases[5][1].matrices), kernel.pack(cases[4][1].matrices)
    assert p5.key == p4.key and not np.array_equal(p5.values, p4.values)
    assert kernel.pack(cases[7][1].matrices).key != p4.key
    rl.simulate(cases[5][1], np.zeros(10))
    folder = kernel.cache_dir()
    if folder is not None:
        assert (folder / f"resetlab_kernel_{p5.key}.py").is_file()
    with pytest.raises(ValueError, match="read-only"):
        cases[5][1].matrices.F[0, 0] = 1.0  # packed once: the matrices cannot change


def test_a_continuous_loop_is_discretised_once(cases, plant, monkeypatch):
    """simulate() on a DualLoop discretises it through a cache keyed by the blocks' contents:
    the same loop again costs nothing, a changed loop is discretised anew."""
    from resetlab.sim import discrete

    calls = []
    real = discrete._discretise  # what the cache calls on a miss
    monkeypatch.setattr(discrete, "_discretise",
                        lambda lp, dt, shared: calls.append(1) or real(lp, dt, shared))
    loop7 = cases[7][0]
    loop = rl.DualLoop(plant, loop7.damping, 0.97 * loop7.tracking, loop7.reset, loop7.shaping)
    r = rl.sine_reference(hz_to_rad(80.0), 1.0, 0.05, DT)[1]
    a = rl.simulate(loop, r, DT)
    b = rl.simulate(loop, r, DT)
    assert len(calls) == 1
    assert_array_equal(a.y, b.y)
    loop.tracking = 0.9 * loop7.tracking  # reassigned: a new discretisation
    c = rl.simulate(loop, r, DT)
    assert len(calls) == 2 and not np.array_equal(c.y, a.y)
    assert_array_equal(c.y, rl.simulate(real(loop, DT, False), r).y)  # its own, uncounted
    loop.tracking.num_array[0, 0][0] *= 1.1  # changed in place: a new discretisation too
    rl.simulate(loop, r, DT)
    assert len(calls) == 3


@pytest.mark.slow
def test_loops_around_one_plant_discretise_it_once(cases, plant, monkeypatch):
    """The run functions remember each block's discrete form by its contents: two loops
    around one plant and damping loop (a design search's many candidates) hold the plant's
    ZOH once, and run to the numbers of a discretisation of their own, bit for bit."""
    from resetlab.sim import discrete

    calls = []
    real = discrete._discrete_plant
    monkeypatch.setattr(discrete, "_discrete_plant",
                        lambda p, dt: calls.append(1) or real(p, dt))
    monkeypatch.setattr(discrete, "_BLOCK_MEMORY", type(discrete._BLOCK_MEMORY)())
    loop7 = cases[7][0]
    loops = [rl.DualLoop(plant, loop7.damping, k * loop7.tracking, loop7.reset, loop7.shaping)
             for k in (0.91, 0.93)]
    r = rl.sine_reference(hz_to_rad(80.0), 1.0, 0.05, DT)[1]
    shared = [rl.simulate(lp, r, DT) for lp in loops]
    assert len(calls) == 1  # both loops: one ZOH of the plant
    for lp, res in zip(loops, shared, strict=True):
        own = rl.simulate(rl.discretise(lp, DT), r)  # the public route: all its own
        assert_array_equal(res.y, own.y)
        assert_array_equal(res.reset_indices, own.reset_indices)
    assert len(calls) == 3


@pytest.mark.slow
def test_cache_knows_delayed_plants_and_general_loops(monkeypatch):
    """A DualLoop around a DelayedPlant, and a ResetLoop with C_pre and C_par, are found in the
    cache (keyed by the loop's class and every block); a changed C_pre, C_par or delay, or
    the same blocks as another class, is discretised anew."""
    from resetlab.sim import discrete

    calls = []
    real = discrete._discretise  # what the cache calls on a miss
    monkeypatch.setattr(discrete, "_discretise",
                        lambda lp, dt, shared: calls.append(1) or real(lp, dt, shared))
    cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    G = rl.DelayedPlant(ct.tf([1e6], [1, 200, 1e6]), 2e-4)
    pi = cg.linear_part * rl.pi_controller(0.3, 600.0)
    dual = rl.DualLoop(G, None, pi, reset=cg.reset_element)
    r = np.sin(300.0 * np.arange(500) * DT)
    rl.simulate(dual, r, DT)
    rl.simulate(dual, r, DT)
    assert len(calls) == 1  # before the DelayedPlant had a fingerprint: 2
    general = rl.ResetLoop(G, cg.reset_element, c_pos=pi)  # the same blocks, another class
    rl.simulate(general, r, DT)
    rl.simulate(general, r, DT)
    assert len(calls) == 2
    general.c_pre = ct.tf([1.0, 400.0], [1.0, 800.0])
    general.c_par = ct.tf([0.1], [1.0])
    rl.simulate(general, r, DT)
    rl.simulate(general, r, DT)
    assert len(calls) == 3
    general.c_par = ct.tf([0.2], [1.0])
    rl.simulate(general, r, DT)
    assert len(calls) == 4
    rl.simulate(rl.DualLoop(rl.DelayedPlant(G.system, 3e-4), None, pi, reset=cg.reset_element),
                r, DT)
    assert len(calls) == 5


@pytest.mark.slow
def test_trigger_at_rounding_level_resets_as_before():
    """A noiseless 1 Hz triangle on Case 7: the error and trigger hover at 1e-17 for long
    stretches, so the reset instants are decided by rounding; the generated kernel keeps the
    previous kernel's sums and so its reset instants (thousands of them)."""
    dl = rl.discretise(paper_case(7), DT)
    r = rl.triangle_reference(hz_to_rad(1.0), 0.13, 1.2, DT)[1]
    res = rl.simulate(dl, r)
    ref = _reference_kernel().simulate_reference(dl.matrices, r)
    assert res.reset_indices.size > 1000
    _assert_same_run(res, ref)


# -- 6. any plant: a python-control model with a delay, a rigid-body mode ----------------------
def test_delayed_plant_discretised_like_a_modal_plant():
    # a mass-spring-damper with a 0.2 ms delay: ZOH and delay tau - dt/2, as for a ModalPlant
    G = rl.DelayedPlant(ct.tf([4e6], [1.0, 400.0, 4e6]), 2e-4)
    d = rl.discretise(rl.DualLoop(G, None, ct.tf([1.0], [1.0]), check_stability=False),
                      DT).plant
    assert d.delay == pytest.approx(2e-4 - DT / 2, rel=1e-12) and d.delay_samples == 6
    # measured: 0.013 dB / 0.0027 deg up to 1 kHz; 0.118 dB (the hold's sinc) / 0.082 deg up
    # to 3 kHz (the ZOH of a second-order plant aliases a little more than the lagged
    # stand-in's 0.020 deg); without the dt/2 the phase would be off by omega dt/2 (16 deg)
    for f_max_hz, db_max, deg_max in ((1000.0, 0.02, 0.005), (3000.0, 0.13, 0.1)):
        w = hz_to_rad(np.geomspace(1.0, f_max_hz, 3000))
        g = d.frequency_response(w) / G.frequency_response(w)
        assert np.max(np.abs(rl.units.mag_to_db(np.abs(g)))) < db_max
        assert np.max(np.abs(rad_to_deg(np.angle(g)))) < deg_max
    # the same transfer function as a ModalPlant (a rigid-body mode) and as a DelayedPlant:
    # the same discrete plant (observed 1e-14 apart)
    wa, tau = hz_to_rad(5000.0), 2.5e-4
    modal = rl.ModalPlant(1.0, tau, wa, (rl.Mode(0.0, 0.0, 0.5),))
    wrapped = rl.DelayedPlant(ct.tf([0.5 * wa], [1.0, wa, 0.0, 0.0]), tau)
    w = hz_to_rad(np.geomspace(1.0, 3000.0, 200))
    dm, dd = (rl.discretise(rl.DualLoop(p, None, ct.tf([1.0], [1.0]), check_stability=False),
                            DT).plant for p in (modal, wrapped))
    assert (dm.delay_samples, dm.delay) == (dd.delay_samples, dd.delay)
    assert_allclose(dd.frequency_response(w), dm.frequency_response(w), rtol=1e-10)


def test_delayed_plant_bad_for_simulation():
    c = ct.tf([1.0], [1.0])
    with pytest.raises(ValueError, match=r"shorter than dt/2"):
        rl.discretise(rl.DualLoop(rl.DelayedPlant(ct.tf([1.0], [1.0, 1.0]), 0.0), None, c,
                                  check_stability=False), DT)
    with pytest.raises(ValueError, match="strictly proper"):
        rl.discretise(rl.DualLoop(rl.DelayedPlant(ct.tf([1.0, 1e3], [1.0, 2e3]), 1e-4), None,
                                  c, check_stability=False), DT)


def _free_mass_loop(plant) -> rl.DualLoop:
    """A free mass 1/(m s^2) (m = 2 kg) under a PID-like controller with a 20 deg CgLp:
    crossover 100 Hz, PM 52 deg (first harmonic), stable."""
    wc = hz_to_rad(100.0)
    cg = rl.design_cglp(np.deg2rad(20.0), wc, wc / 2, gamma=0.0)
    pid = rl.pi_controller(2e5, wc / 10) * rl.lead_lag(wc / 4, 4 * wc) * rl.lowpass(10 * wc)
    return rl.DualLoop(plant, None, cg.linear_part * pid, reset=cg.reset_element)


@pytest.mark.slow
def test_free_mass_with_delay_matches_hosidf():
    mass, tau = ct.tf([1.0], [2.0, 0.0, 0.0]), 5e-4
    loop = _free_mass_loop(rl.DelayedPlant(mass, tau))
    w = hz_to_rad(100.0) * np.array([1.0, 1.4, 2.0, 3.0])  # from the crossover up
    m = rl.measure_responses(loop, w, dt=DT)[0]
    assert_array_equal(m.resets_per_period, 2.0)
    q = m.S / loop.sensitivity(m.omega, 1)
    # measured: within 0.117 dB / 0.60 deg (the HOSIDF assumes a sinusoidal e)
    db = np.abs(rl.units.mag_to_db(np.abs(q)))
    assert np.max(db) < 0.25 and np.max(np.abs(rad_to_deg(np.angle(q)))) < 3.0
    # the same model as a plain python-control plant (tf times a Pade of the delay) has no
    # delay to shorten: the sampled loop carries the hold's dt/2 on top, so it matches the
    # HOSIDF of the model with tau + dt/2 (0.121 dB / 0.62 deg) and is further from its own
    # (0.244 dB against 0.117 dB)
    pade = _free_mass_loop(mass * ct.tf(*ct.pade(tau, 12)))
    mp = rl.measure_responses(pade, w, dt=DT)[0]
    q = mp.S / _free_mass_loop(rl.DelayedPlant(mass, tau + DT / 2)).sensitivity(mp.omega, 1)
    assert np.max(np.abs(rl.units.mag_to_db(np.abs(q)))) < 0.25
    assert np.max(np.abs(rad_to_deg(np.angle(q)))) < 3.0
    own = np.abs(rl.units.mag_to_db(np.abs(mp.S / pade.sensitivity(mp.omega, 1))))
    assert np.max(own) > np.max(db) + 0.08
