"""HOSIDF: closed forms, identities, and an independent simulation route."""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose

import resetlab as rl
from reference import periodic_reset_response
from resetlab.units import rad_to_deg


def test_clegg_closed_forms():
    # Clegg integrator: w|H_1| = sqrt(1 + 16/pi^2), angle -38.15 deg, H_n = 4/(pi n w) (odd n)
    w = np.geomspace(0.1, 1e4, 50)
    R = rl.clegg()
    h1 = rl.hosidf(R, w)
    assert_allclose(w * np.abs(h1), np.sqrt(1 + 16 / np.pi**2), rtol=1e-12)  # exact identity
    assert_allclose(rad_to_deg(np.angle(h1)), -38.1460, atol=5e-5)  # printed to 4 decimals
    for n in (3, 5, 7, 9):
        assert_allclose(rl.hosidf(R, w, n), 4 / (np.pi * n * w), rtol=1e-12)


def test_even_harmonics_vanish(rng):
    R = rl.ResetElement(-rng.uniform(10, 100), 1.0, 2.0, 0.5, 0.3)
    for n in (2, 4, 6):
        assert np.all(rl.hosidf(R, [1.0, 10.0, 100.0], n) == 0)


@pytest.mark.slow
def test_no_reset_gives_base_linear(rng):
    # A_rho = I: no state jumps, H_1 = R_bl(jw), higher harmonics vanish
    A = -np.diag([30.0, 300.0]) + rng.standard_normal((2, 2))
    R = rl.ResetElement(A, [1.0, 2.0], [[0.5, -1.0]], 0.2, np.eye(2))
    w = np.geomspace(1, 1e4, 30)
    assert_allclose(rl.hosidf(R, w), R.base_linear(1j * w), rtol=1e-10)
    assert_allclose(rl.hosidf(R, w, 3), 0, atol=1e-12)


def test_shape_and_vectorisation():
    R = rl.clegg()
    w = np.geomspace(1, 100, 12).reshape(3, 4)
    h = rl.hosidf(R, w)
    assert h.shape == (3, 4)
    assert_allclose(h.ravel(), [rl.hosidf(R, [x])[0] for x in w.ravel()], rtol=1e-13)


def _random_element(rng, n_states):
    """A random stable element with a random diagonal reset matrix."""
    M = rng.standard_normal((n_states, n_states))
    A = -(M @ M.T + np.eye(n_states)) * rng.uniform(50, 500)
    B = rng.standard_normal(n_states)
    C = rng.standard_normal(n_states)
    gammas = rng.uniform(-0.9, 0.9, n_states)
    return rl.ResetElement(A, B, C, rng.uniform(-1, 1), np.diag(gammas))


@pytest.mark.slow
@pytest.mark.parametrize("n_states", [1, 2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_against_periodic_simulation(n_states, seed):
    """The formula against an exact steady-state simulation of the element alone.

    The trigger is phase shifted by a shaping filter (a lead-lag), as in a
    shaped open loop. Agreement 1e-5 relative: the reference integrates exactly
    (matrix exponentials, Gauss-Legendre on smooth segments), so the residual
    is rounding (seen ~1e-12); 1e-5 leaves room for ill-conditioned draws.
    """
    rng = np.random.default_rng(100 + 10 * n_states + seed)
    R = _random_element(rng, n_states)
    shaping = rl.lead_lag(rng.uniform(50, 200), rng.uniform(400, 2000))
    for w in rng.uniform(20, 2000, 3):
        phi = float(np.angle(shaping(1j * w)))
        ref = periodic_reset_response(R.A_R, R.B_R, R.C_R, R.D_R, R.A_rho, w, phi)
        scale = abs(ref[1])
        for n in (1, 3, 5):
            got = rl.hosidf(R, [w], n, shaping=shaping)[0]
            assert abs(got - ref[n]) <= 1e-5 * max(abs(ref[n]), 1e-3 * scale), (n, w)


def test_shaping_only_phase_matters():
    # A shaping filter's gain does not change the open-loop HOSIDF; its phase does.
    R = rl.pfore(100.0, 0.5, 0.0)
    w = np.geomspace(10, 1e4, 40)
    cs = rl.lead_lag(50.0, 500.0)
    assert_allclose(rl.hosidf(R, w, 3, shaping=7.5 * cs), rl.hosidf(R, w, 3, shaping=cs),
                    rtol=1e-12)
    assert not np.allclose(rl.hosidf(R, w, 3, shaping=cs), rl.hosidf(R, w, 3))


@pytest.mark.parametrize("bad", [[1.0, -2.0], [0.0], [np.nan], [np.inf], []])
def test_bad_frequencies(bad):
    with pytest.raises(ValueError, match="omega"):
        rl.hosidf(rl.clegg(), bad)


def test_bad_arguments():
    with pytest.raises(ValueError, match="n must be a positive integer"):
        rl.hosidf(rl.clegg(), [1.0], n=0)
    with pytest.raises(TypeError, match="R must be a ResetElement"):
        rl.hosidf("clegg", [1.0])
    with pytest.raises(TypeError, match="shaping"):
        rl.hosidf(rl.clegg(), [1.0], shaping=3.0)
    with pytest.raises(ValueError, match="continuous-time"):
        rl.hosidf(rl.clegg(), [1.0], shaping=ct.tf([1], [1, 0.5], 0.01))
