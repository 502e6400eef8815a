"""The modal plant model and its data file."""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose

import resetlab as rl
from resetlab.paper import load_stage, paper_case
from resetlab.paper.calibration import PARAMETERS
from resetlab.plant import ModalPlant, Mode
from resetlab.units import hz_to_rad, rad_to_hz


@pytest.fixture
def plant():
    return load_stage()


def test_stored_plant_is_physical(plant):
    # inside the calibration's physical bounds (resetlab.paper.calibration.PARAMETERS: zeta_1 <=
    # 0.05, tau >= 45 us, ...), positive residues, modes near the paper's
    r = [m.residue for m in plant.modes]
    value = {"gain": plant.gain, "delay": plant.delay, "f_lag_hz": rad_to_hz(plant.omega_lag),
             "r2_over_r1": r[1] / r[0], "r3_over_r1": r[2] / r[0]}
    for i, m in enumerate(plant.modes, start=1):
        value[f"f{i}_hz"], value[f"zeta{i}"] = rad_to_hz(m.omega), m.zeta
    for name, lo, hi in PARAMETERS:
        assert lo <= value[name] <= hi, name
    assert plant.modes[0].zeta <= 0.05 and plant.delay >= 45e-6
    assert all(m.residue > 0 for m in plant.modes)
    assert_allclose(sum(m.residue for m in plant.modes), 1.0, rtol=1e-12)
    f = [m.omega / (2 * np.pi) for m in plant.modes]
    assert 690 < f[0] < 730 and 1100 < f[1] < 1200 and f[2] >= 2000
    assert plant.interlaced()
    prov = plant.provenance
    assert "Table VI" in prov["fitted_to"] and len(prov["residuals"]) == 28


def test_response_equals_realisation(plant):
    w = hz_to_rad(np.geomspace(1, 3000, 50))
    g = plant.undelayed()
    # exact delay times the delay-free state space: the same function by two routes
    assert_allclose(plant(1j * w), np.exp(-1j * w * plant.delay) * g(1j * w), rtol=1e-10)
    # Pade order 12 of a 200 us delay is accurate to ~1e-9 below 1 kHz (omega tau < 1.3)
    low = w[w < hz_to_rad(1000)]
    assert_allclose(plant.realisation(12)(1j * low), plant(1j * low), rtol=1e-6)
    assert_allclose(plant.dc_gain, abs(plant(1e-9j)), rtol=1e-9)


def test_mode_validation():
    with pytest.raises(ValueError, match="collocated"):
        Mode(100.0, 0.02, -0.1)
    with pytest.raises(ValueError, match="zeta must be in"):
        Mode(100.0, 1.5, 0.1)
    with pytest.raises(ValueError, match="delay must be >= 0"):
        ModalPlant(1.0, -1e-6, 1e4, (Mode(100.0, 0.02, 1.0),))
    with pytest.raises(ValueError, match="malformed plant data"):
        ModalPlant.from_dict({"gain": 1.0})


def test_round_trip(tmp_path, plant):
    path = rl.plant.save_plant(plant, tmp_path / "p.json")
    again = rl.load_plant(path)
    assert again == plant
    with pytest.raises(FileNotFoundError, match="no plant data"):
        rl.load_plant(tmp_path / "missing.json")


def test_measured_data_range_check(plant):
    grid = hz_to_rad(np.geomspace(10, 1000, 200))
    frd = ct.frd(plant(1j * grid), grid)
    assert_allclose(rl.lti.frd_response(frd, grid[5:7]), plant(1j * grid[5:7]), rtol=1e-12)
    with pytest.raises(ValueError, match="outside the measured range"):
        rl.lti.frd_response(frd, [hz_to_rad(2000.0)])


# -- DelayedPlant: any python-control model with a pure delay ----------------------------------
MSD = ct.tf([4e6], [1.0, 400.0, 4e6])  # mass-spring-damper: 2000 rad/s, zeta = 0.1, G(0) = 1


def test_delayed_plant_follows_the_protocol():
    G = rl.DelayedPlant(MSD, 2e-4)
    assert G.system is MSD and G.delay == 2e-4 and "delay=0.0002" in repr(G)
    w = hz_to_rad(np.geomspace(1.0, 3000.0, 50))
    s = 1j * w
    # exact delay times the model, by python-control's own evaluation of the tf
    assert_allclose(G(s), MSD(s) * np.exp(-s * 2e-4), rtol=1e-12)
    assert_allclose(G.frequency_response(w), G(s), rtol=0)
    assert G(s.reshape(5, 10)).shape == (5, 10)  # any shape of s
    assert isinstance(G.undelayed(), ct.StateSpace)
    assert_allclose(G.undelayed()(s), MSD(s), rtol=1e-10)
    # Pade order 12 of 200 us: ~1e-9 below 1 kHz (as for the ModalPlant above)
    low = s[w < hz_to_rad(1000.0)]
    assert_allclose(G.realisation(12)(low), G(low), rtol=1e-6)
    assert G.realisation(4).nstates == 2 + 4
    assert rl.DelayedPlant(MSD, 0.0).realisation().nstates == 2  # no delay: the model alone
    assert G.dc_gain == pytest.approx(1.0, rel=1e-12)
    assert rl.DelayedPlant(ct.ss(-2 * MSD), 1e-3).dc_gain == pytest.approx(-2.0, rel=1e-12)


def test_delayed_plant_with_a_pole_at_zero_has_no_dc_gain():
    free_mass = rl.DelayedPlant(ct.tf([1.0], [2.0, 0.0, 0.0]), 5e-4)
    assert_allclose(free_mass(np.array([100j])), [np.exp(-0.05j) / (2 * (100j) ** 2)],
                    rtol=1e-12)
    for plant in (free_mass, rl.DelayedPlant(ct.ss(ct.tf([1.0], [1.0, 5.0, 0.0])), 0.0)):
        with pytest.raises(ValueError, match=r"pole at s = 0 .* DC gain G\(0\) is infinite"):
            _ = plant.dc_gain


def test_delayed_plant_bad_inputs():
    with pytest.raises(TypeError, match="system must be a python-control LTI"):
        rl.DelayedPlant(lambda s: 1 / s, 1e-4)
    with pytest.raises(TypeError, match="system must be .* got FrequencyResponseData"):
        rl.DelayedPlant(ct.frd([1.0, 0.5], [1.0, 10.0]), 1e-4)
    with pytest.raises(ValueError, match="system must be SISO; got 2 inputs"):
        rl.DelayedPlant(ct.rss(2, 1, 2), 1e-4)
    with pytest.raises(ValueError, match="system must be continuous-time; got dt=0.001"):
        rl.DelayedPlant(ct.tf([1.0], [1.0, -0.5], 1e-3), 1e-4)
    with pytest.raises(ValueError, match="system must be proper"):
        rl.DelayedPlant(ct.tf([1.0, 0.0, 0.0], [1.0, 1.0]), 1e-4)
    with pytest.raises(ValueError, match=r"delay must be >= 0 \[s\]; got -1e-06"):
        rl.DelayedPlant(MSD, -1e-6)
    for bad in (np.nan, np.inf):
        with pytest.raises(ValueError, match="delay must be finite"):
            rl.DelayedPlant(MSD, bad)
    for bad in ("1e-4", True, None):
        with pytest.raises(TypeError, match="delay must be a real number"):
            rl.DelayedPlant(MSD, bad)
    with pytest.raises(ValueError, match="pade_order must be an integer >= 1"):
        rl.DelayedPlant(MSD, 1e-4).realisation(0)


# -- rigid-body modes ---------------------------------------------------------------------------
def test_rigid_body_mode_equals_hand_written_transfer_function():
    K, tau, wa, w1, z1 = 0.5, 1e-4, 2e4, 3000.0, 0.05
    G = ModalPlant(K, tau, wa, (Mode(w1, z1, 3.0), Mode(0.0, 0.0, 2e5)))
    # flexible residues normalised to sum 1 (3.0 -> 1.0); the rigid one kept; sorted
    assert G.modes == (Mode(0.0, 0.0, 2e5), Mode(w1, z1, 1.0)) and G.has_rigid_body
    assert G.modes[0].rigid and not G.modes[1].rigid
    hand = K * ct.tf([wa], [1.0, wa]) * (ct.tf([2e5], [1.0, 0.0, 0.0])
                                         + ct.tf([w1**2], [1.0, 2 * z1 * w1, w1**2]))
    s = 1j * np.geomspace(10.0, 2e4, 60)
    assert_allclose(G(s), hand(s) * np.exp(-s * tau), rtol=1e-12)
    assert_allclose(G.undelayed()(s), hand(s), rtol=1e-10)
    assert G.undelayed().nstates == 5
    assert_allclose(G.realisation(12)(s[:30]), G(s[:30]), rtol=1e-6)
    assert G.interlaced()  # the anti-resonance lies between 0 and w1
    with pytest.raises(ValueError, match=r"rigid-body mode .* G\(0\) is infinite.* NRC gain"):
        _ = G.dc_gain
    # anything that needs G(0) says so: the paper's NRC gain gamma/|G(0)|
    with pytest.raises(ValueError, match=r"G\(0\) is infinite"):
        paper_case(1, plant=G)
    # the free mass alone: K r/s^2
    mass = ModalPlant(1.0, 0.0, 1e6, (Mode(0.0, 0.0, 0.5),))
    assert mass.modes == (Mode(0.0, 0.0, 0.5),)
    assert_allclose(mass(s), 0.5 * 1e6 / (s + 1e6) / s**2, rtol=1e-12)


def test_rigid_body_mode_validation_and_round_trip(tmp_path):
    with pytest.raises(ValueError, match=r"zeta must be 0 for a rigid-body mode .* got 0.02"):
        Mode(0.0, 0.02, 1.0)
    with pytest.raises(ValueError, match=r"omega must be > 0 \[rad/s\], or 0 for a rigid"):
        Mode(-1.0, 0.02, 1.0)
    with pytest.raises(ValueError, match="zeta must be in"):
        Mode(100.0, 0.0, 1.0)  # a flexible mode still needs 0 < zeta < 1
    with pytest.raises(ValueError, match="collocated"):
        Mode(0.0, 0.0, -1.0)
    G = ModalPlant(1.0, 1e-4, 1e4, (Mode(0.0, 0.0, 1e5), Mode(1000.0, 0.05, 1.0)))
    assert rl.load_plant(rl.save_plant(G, tmp_path / "rigid.json")) == G


def _realised_from_scratch(p: ModalPlant, order: int) -> ct.StateSpace:
    """What realisation() computes, every part made here (python-control alone)."""
    modal = ct.ss(sum((m._tf() for m in p.modes), ct.tf([0.0], [1.0])))
    lag = ct.ss(ct.tf([p.omega_lag], [1.0, p.omega_lag]))
    num, den = ct.pade(p.delay, order)
    return ct.ss(ct.ss(ct.tf(num, den)) * ct.ss(p.gain * modal * lag))


@pytest.mark.slow  # 64 realisations (half a second)
def test_realisations_of_plant_variants_are_made_bit_for_bit_and_never_shared(plant):
    """The parts kept between realisations (modal sum, lag, Pade) give the matrices made from
    scratch bit for bit, for plants that share some parts and not others; each call hands out
    a new object, so changing one changes no later realisation."""
    first = plant.modes[0]
    variants = [ModalPlant(plant.gain * g, plant.delay * d, plant.omega_lag,
                           (Mode(first.omega * f, first.zeta, first.residue), *plant.modes[1:]))
                for f in (1.0, 1.1) for d in (1.0, 0.8) for g in (1.0, 1.2)]
    for p in variants + variants[::-1]:  # the second pass finds every part kept
        for order in (12, 4):
            got, want = p.realisation(order), _realised_from_scratch(p, order)
            for name in "ABCD":
                assert getattr(got, name).tobytes() == getattr(want, name).tobytes(), name
    a, b = plant.realisation(), plant.realisation()
    assert a is not b and a.A is not b.A
    a.A[:] = 0.0
    assert plant.realisation().A.tobytes() == _realised_from_scratch(plant, 12).A.tobytes()
    u = plant.undelayed()
    u.B[:] = 0.0
    assert np.any(plant.undelayed().B != 0.0)
