"""The tracking experiment's virtual stage (resetlab.paper.virtual_stage): its calibration, its
recorded values, and the hysteresis model against the linear one."""

from __future__ import annotations

import json

import numpy as np
import pytest

import resetlab as rl
from resetlab import experiment
from resetlab.paper import SAMPLE_TIME, paper_case
from resetlab.paper import virtual_stage as vs
from resetlab.paper.results import load_expected


@pytest.fixture(scope="module")
def targets():
    paper = {(e.case, e.quantity): e.value for e in load_expected("tracking")
             if e.artefact == "Table VII"}
    return {(1, f): paper[1, f"rms_error_at_{f:g}hz"] for f in vs.TABLE_VII_HZ}


@pytest.fixture(scope="module")
def case1():
    return rl.discretise(paper_case(1), SAMPLE_TIME)


@pytest.mark.slow
@pytest.mark.parametrize("model", vs.MODELS)
def test_calibration_reproduces_the_recorded_stage(targets, model):
    """The recorded package data are what the calibration gives (to its own 1e-6), and the
    calibration meets its Case 1 cells to 1e-6."""
    cal = vs.calibrate_virtual_stage(targets, model)
    vs.check_recorded(cal, vs.load_virtual_stage(model))
    assert cal.relative_residual <= 1e-6
    assert cal.cells == vs.CALIBRATION_CELLS[model]
    rec = vs.load_virtual_stage(model)
    assert [c["f_hz"] for c in rec.provenance["calibrated_on"]] == [f for _, f in cal.cells]


@pytest.mark.slow
def test_linear_stage_is_the_amplitude_noise_calibration(targets, case1):
    """The linear model is calibrate_amplitude_noise on Case 1 at 100 and
    1 Hz with the tracking notebook's runs: the same numbers."""
    def cell(f):
        w = rl.units.hz_to_rad(f)
        per = vs.VirtualStage.periods(f)

        def rms(a, s):
            res = experiment.tracking_run(case1, w, a, periods=per, settle=vs.SETTLE_S,
                                          noise_std=s, seed=vs.NOISE_SEED)
            return rl.signals.rms_over_periods(res.e, res.dt, w, per)
        return rms
    ref = vs.calibrate_amplitude_noise(cell(100.0), cell(1.0), targets[1, 100.0],
                                       targets[1, 1.0])
    st = vs.load_virtual_stage("linear")
    assert st.amplitude == pytest.approx(ref.amplitude, rel=1e-12)
    assert st.noise_std == pytest.approx(ref.noise_std, rel=1e-12)
    assert st.hysteresis is None


def test_zero_width_is_the_linear_stage(case1):
    """The hysteresis model with h = 0 is the linear model: the operator is the identity (no
    loss, in-phase gain 1), so every cell equals the linear stage's (to rounding)."""
    a, s = 0.12, 8e-4
    hy = vs.VirtualStage("hysteresis", a, s, 0.0)
    li = vs.VirtualStage("linear", a, s)
    for f in (1.0, 20.0, 100.0):
        assert hy.rms(case1, f) == pytest.approx(li.rms(case1, f), rel=1e-12)


def test_the_hysteresis_stage_parameters_are_plausible():
    """The recorded calibration: A small against the stroke, h within PI's small-signal range
    (1-5 %), sigma sub-nm to a few nm (the bounds are the plausible ranges)."""
    st = vs.load_virtual_stage()
    assert st.model == vs.DEFAULT_MODEL == "hysteresis"
    for name, (lo, hi) in vs.BOUNDS.items():
        assert lo < getattr(st, name) < hi, name
    assert 0.01 < st.width_ratio < 0.05
    op = st.hysteresis
    u = st.amplitude / st.plant.dc_gain
    assert op.width_ratio(u) == pytest.approx(st.width_ratio, rel=1e-9)
    assert op.inphase_gain(u) == pytest.approx(1.0, abs=1e-9)


def test_hysteresis_flattens_the_growth(case1):
    """The mechanism of the model: on Case 1 the hysteresis stage's error grows more slowly
    with frequency over 5-50 Hz than the linear stage's, both noiseless (the linear loop's
    lag error grows about as f^1.2; an input disturbance that does not shrink with f adds a
    part that grows as f below f_i and is flat above it)."""
    f = (5.0, 10.0, 20.0, 50.0)
    hy, li = vs.load_virtual_stage("hysteresis"), vs.load_virtual_stage("linear")
    e_h = [hy.rms(case1, x, noise=False) for x in f]
    e_l = [li.rms(case1, x, noise=False) for x in f]
    assert vs.growth_exponent(f, e_l) > 1.15
    assert vs.growth_exponent(f, e_h) < vs.growth_exponent(f, e_l) - 0.3


def test_growth_exponent():
    f = np.array(vs.TABLE_VII_HZ)
    assert vs.growth_exponent(f, 3.0 * f ** 0.7) == pytest.approx(0.7, abs=1e-12)
    with pytest.raises(ValueError, match="two frequencies"):
        vs.growth_exponent([1.0, 100.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="finite and > 0"):
        vs.growth_exponent([5.0, 10.0], [1.0, 0.0])


def test_bad_input(targets, tmp_path):
    with pytest.raises(ValueError, match="model must be one of"):
        vs.load_virtual_stage("bouc-wen")
    with pytest.raises(ValueError, match="lacks the calibration cells"):
        vs.calibrate_virtual_stage({(1, 100.0): 0.03}, "hysteresis")
    with pytest.raises(ValueError, match="amplitude must be > 0"):
        vs.VirtualStage("linear", -0.1, 1e-3)
    with pytest.raises(ValueError, match="width_ratio must be 0 for the linear model"):
        vs.VirtualStage("linear", 0.1, 1e-3, 0.02)
    path = tmp_path / "stage.json"
    path.write_text(json.dumps({"models": {}}))
    with pytest.raises(ValueError, match="does not hold the 'linear' virtual stage"):
        vs.load_virtual_stage("linear", path)
    rec = vs.load_virtual_stage()
    moved = vs.StageCalibration(vs.VirtualStage("hysteresis", rec.amplitude * 1.01,
                                                rec.noise_std, rec.width_ratio), (), (), (), 0)
    with pytest.raises(ValueError, match="amplitude"):
        vs.check_recorded(moved, rec)


def test_saved_stages_load_back(tmp_path):
    stages = [vs.load_virtual_stage(m) for m in vs.MODELS]
    path = vs.save_virtual_stages(stages, tmp_path / "s.json")
    for st in stages:
        back = vs.load_virtual_stage(st.model, path)
        assert back == st


# -- calibration ---------------------------------------------------------------------------------
def test_calibration_recovers_amplitude_and_noise_synthetic():
    """A model with a cross term (RMS^2 = A^2 u^2 + s^2 v^2 + 2 A s c) is recovered exactly."""
    def cell(u, v, c):
        return lambda a, s: np.sqrt(a * a * u * u + s * s * v * v + 2 * a * s * c)

    hi, lo = cell(0.25, 1.03, 0.004), cell(0.0006, 1.03, 0.0002)
    a0, s0 = 0.13, 9.6e-4
    cal = vs.calibrate_amplitude_noise(hi, lo, hi(a0, s0), lo(a0, s0), rtol=1e-10)
    assert cal.amplitude == pytest.approx(a0, rel=1e-8)
    assert cal.noise_std == pytest.approx(s0, rel=1e-8)
    assert cal.iterations >= 1 and cal.relative_residual <= 1e-10
    with pytest.raises(ValueError, match="no amplitude and noise level"):
        # the noise cell asks for less than the noiseless error the amplitude cell implies
        vs.calibrate_amplitude_noise(cell(0.25, 1.0, 0), cell(0.2, 1.0, 0), 0.03, 1e-4)
    with pytest.raises(TypeError, match="callables"):
        vs.calibrate_amplitude_noise(1.0, lo, 0.03, 1e-3)


def test_calibration_recovers_a_simulated_linear_loop(stand_in_plant):
    """Case 1 tracking with a known amplitude and seeded noise: both come back."""
    dl, seed = rl.discretise(paper_case(1, plant=stand_in_plant), SAMPLE_TIME), 11

    def cell(f_hz, periods):
        w = rl.units.hz_to_rad(f_hz)
        return lambda a, s: experiment.tracking_rms(dl, w, a, periods=periods, settle=0.1,
                                            noise_std=s, seed=seed)

    hi, lo = cell(100.0, 4), cell(2.0, 1)
    a0, s0 = 0.12, 1.1e-3
    cal = vs.calibrate_amplitude_noise(hi, lo, hi(a0, s0), lo(a0, s0), rtol=1e-9)
    # linear loop, same draw every call: the system is exact up to the iteration's tolerance
    assert cal.amplitude == pytest.approx(a0, rel=1e-6)
    assert cal.noise_std == pytest.approx(s0, rel=1e-6)
