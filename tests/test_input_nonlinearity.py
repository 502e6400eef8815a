"""The simulator's input-nonlinearity slot and noise samples (``input_nonlinearity``, ``noise``).

Checked against independent routes: the operator's numpy reference applied to the recorded
command, the same loop driven by the precomputed disturbance ``Phi(u) - u``, runs of one call
against single runs, and the identity operator against the kernel without the slot, bit for bit.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

import resetlab as rl
from resetlab import experiment, signals
from resetlab.paper import SAMPLE_TIME, paper_case
from resetlab.units import hz_to_rad


@pytest.fixture(scope="module")
def case7():
    return rl.discretise(paper_case(7), SAMPLE_TIME)


@pytest.fixture(scope="module")
def case1():
    return rl.discretise(paper_case(1), SAMPLE_TIME)


def _triangle(f_hz, amplitude=0.12, periods=4):
    w = hz_to_rad(f_hz)
    return signals.triangle_reference(w, amplitude, 0.2 + periods * 2 * np.pi / w, SAMPLE_TIME)[1]


def _operator(h=0.0274, amplitude=0.12 / 0.523):
    return rl.PrandtlIshlinskii.uniform(amplitude, h, 64)


SIGNALS = ("e", "e_s", "u", "u_r", "y")


@pytest.mark.slow
@pytest.mark.parametrize("f_hz", [1.0, 20.0, 300.0])
def test_identity_operator_is_bit_identical(case7, f_hz):
    """No plays, unit weights: the generated variant with the slot gives the kernel's runs bit
    for bit (the slot adds exactly 0 to the disturbance), noise, resets and all."""
    r = _triangle(f_hz)
    ident = rl.PrandtlIshlinskii(np.zeros(0), np.zeros(0))
    a = rl.simulate(case7, r, noise_std=8e-4, seed=3)
    b = rl.simulate(case7, r, noise_std=8e-4, seed=3, input_nonlinearity=ident)
    for name in SIGNALS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.reset_indices, b.reset_indices) and a.reset_indices.size > 0
    assert a.u_p is None and np.array_equal(b.u_p, b.u)


def test_plant_input_is_the_operator_of_the_command(case7):
    """u_p recorded by the kernel equals the operator's numpy reference applied to the
    recorded command u (same clamps, the sum in index order: to rounding)."""
    op = _operator()
    res = rl.simulate(case7, _triangle(20.0), noise_std=8e-4, seed=3, input_nonlinearity=op)
    ref = op.apply(np.asarray(res.u))
    assert np.max(np.abs(ref - res.u_p)) <= 1e-13 * np.ptp(res.u_p)
    assert np.max(np.abs(res.u_p - res.u)) > 1e-3 * np.ptp(res.u)  # the operator acts


@pytest.mark.slow
@pytest.mark.parametrize("case", [1, 7])
def test_same_as_loop_driven_by_the_disturbance(case, case1, case7):
    """The closed loop with the operator equals the plain loop driven by the input disturbance
    d = u_p - u taken from that run: same plant output and error to rounding (1e-12 of the
    error's range), and the plain loop's input u + d is the operator's u_p."""
    dl = case1 if case == 1 else case7
    op = _operator()
    r = _triangle(10.0)
    res = rl.simulate(dl, r, noise_std=8e-4, seed=5, input_nonlinearity=op)
    d = np.asarray(res.u_p) - np.asarray(res.u)
    plain = rl.simulate(dl, r, noise_std=8e-4, seed=5, disturbance=d)
    scale = np.ptp(res.e)
    assert np.max(np.abs(plain.y - res.y)) <= 1e-12 * scale
    assert np.max(np.abs(plain.e - res.e)) <= 1e-12 * scale
    assert np.max(np.abs(plain.u - res.u_p)) <= 1e-12 * np.ptp(res.u_p)


def test_many_runs_each_start_virgin(case1, case7):
    """In one call every run starts with the plays at 0: equal to the single runs (threads)."""
    op = _operator()
    R = np.vstack([signals.triangle_reference(hz_to_rad(f), 0.12, 0.3, SAMPLE_TIME)[1]
                   for f in (5.0, 20.0, 50.0, 100.0)])
    many = rl.simulate_many([case1, case7, case1, case7], R, input_nonlinearity=op)
    for i, res in enumerate(many):
        one = rl.simulate(case1 if i % 2 == 0 else case7, R[i], input_nonlinearity=op)
        assert np.array_equal(one.e, res.e) and np.array_equal(one.u_p, res.u_p)


def test_hysteresis_is_an_input_disturbance_of_the_linear_loop(case1):
    """Case 1 is linear: the error with the operator minus the error without it is the loop's
    response to d = u_p - u, and its first harmonic is -(P S)(j w) D_1 with P the damped plant
    and S the sensitivity of the continuous loop (the describing route: within 3 % at 20 Hz,
    the sampled loop's own delay and Tustin warping at 20 Hz are far below that)."""
    op = _operator(0.03)
    f = 20.0
    w = hz_to_rad(f)
    per = 4
    r = _triangle(f, periods=per)
    lin = rl.simulate(case1, r)
    hys = rl.simulate(case1, r, input_nonlinearity=op)
    win, _ = signals.steady_window(r.size, SAMPLE_TIME, w, periods=per)
    t = np.arange(r.size)[win] * SAMPLE_TIME
    basis = np.exp(-1j * w * t)
    de = 2 * np.mean((hys.e - lin.e)[win] * basis)
    d1 = 2 * np.mean((np.asarray(hys.u_p) - np.asarray(hys.u))[win] * basis)
    loop = paper_case(1)
    g = complex(np.squeeze(loop.plant(1j * w)))
    cd = complex(np.squeeze(ct.evalfr(loop.damping, 1j * w)))
    p_damped = g / (1 + g * cd)
    s = complex(loop.sensitivity([w])[0])
    predicted = -p_damped * s * d1
    assert abs(de / predicted - 1) < 0.03


def test_noise_samples_equal_noise_std_draw(case7):
    """Noise given as samples is the noise drawn from noise_std with the same seed."""
    r = _triangle(20.0)
    n = np.random.default_rng(11).normal(0.0, 8e-4, r.size)
    a = rl.simulate(case7, r, noise_std=8e-4, seed=11)
    b = rl.simulate(case7, r, noise=n)
    assert np.array_equal(a.e, b.e) and np.array_equal(a.reset_indices, b.reset_indices)
    c = experiment.tracking_run(case7, hz_to_rad(20.0), 0.12, periods=4,
                                noise=lambda m: np.random.default_rng(11).normal(0, 8e-4, m))
    d = experiment.tracking_run(case7, hz_to_rad(20.0), 0.12, periods=4, noise_std=8e-4, seed=11)
    assert np.array_equal(c.e, d.e)


def test_bad_arguments(case7):
    r = _triangle(20.0)
    with pytest.raises(TypeError, match="input_nonlinearity must be None or a"):
        rl.simulate(case7, r, input_nonlinearity=(np.zeros(1), np.ones(1), 1.0, 1.0))
    with pytest.raises(ValueError, match="not both"):
        rl.simulate(case7, r, noise_std=1e-3, noise=np.zeros(r.size))
    with pytest.raises(ValueError, match="seed draws the noise of noise_std"):
        rl.simulate(case7, r, noise=np.zeros(r.size), seed=3)
    with pytest.raises(ValueError, match="noise must have the reference's shape"):
        rl.simulate(case7, r, noise=np.zeros(r.size - 1))
    bad = np.zeros(r.size)
    bad[7] = np.nan
    with pytest.raises(ValueError, match="noise must be finite"):
        rl.simulate(case7, r, noise=bad)


def test_divergence_is_reported_with_the_operator():
    """An unstable loop with the slot still stops with the divergence error."""
    g = ct.tf([1.0], [1.0, -1.0])  # unstable plant, too little gain to hold it
    loop = rl.DualLoop(g, None, ct.tf([0.1], [1.0]), check_stability=False)
    r = np.ones(200_000)
    with pytest.raises(rl.SimulationDivergedError):
        rl.simulate(loop, r, 1e-3, input_nonlinearity=_operator(0.02, 1.0))
