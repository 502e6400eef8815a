"""Bad input gets a clear error naming the argument, its value and what is allowed.

One row per kind of bad input (empty, NaN, inf, wrong type, wrong shape, out of range, above
Nyquist, unstable, non-proper, corrupted files, inconsistent combinations): the call, the
exception type, and a pattern the message must match (the argument's name and what is allowed,
or the offending value). None of them may return a NaN or a plausible wrong value.
"""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pytest

import resetlab as rl
from resetlab import margins, signals, units
from resetlab.paper import paper_case, paper_spec
from resetlab.paper.runner import ParameterError, check_parameters
from resetlab.units import hz_to_rad

DT = 30e-6
W = hz_to_rad(np.geomspace(1.0, 5000.0, 400))


def _loop(**kw):
    """A mass-spring-damper (1000 rad/s) with a PI and a PFORE: small, stable, fast."""
    args = dict(plant=ct.tf([1e6], [1.0, 200.0, 1e6]), damping=None,
                tracking=rl.pi_controller(1.0, hz_to_rad(10.0)),
                reset=rl.pfore(100.0, 1.0, 0.0))
    args.update(kw)
    return rl.DualLoop(**args)


def _result(linear: bool = False):
    loop = _loop(reset=None) if linear else _loop()
    t, r = rl.sine_reference(hz_to_rad(50.0), 1.0, 0.1, DT)
    return rl.simulate(loop, r, DT)


def _write(tmp, text):
    p = tmp / "plant.json"
    p.write_text(text)
    return p


GOOD_PLANT = {"gain": 0.5, "delay": 1e-4, "omega_lag": 2e4,
              "modes": [{"omega": 4000.0, "zeta": 0.02, "residue": 1.0}]}

CASES = [
    # -- frequencies and scalars ------------------------------------------------------------
    ("hosidf empty omega", lambda: rl.hosidf(rl.clegg(), []), ValueError, "omega must hold"),
    ("hosidf NaN omega", lambda: rl.hosidf(rl.clegg(), [np.nan]), ValueError,
     r"omega must be finite and > 0.*nan"),
    ("hosidf inf omega", lambda: rl.hosidf(rl.clegg(), [np.inf]), ValueError,
     r"omega must be finite and > 0.*inf"),
    ("hosidf negative omega", lambda: rl.hosidf(rl.clegg(), [-1.0]), ValueError,
     r"omega must be finite and > 0.*-1\.0"),
    ("hosidf string omega", lambda: rl.hosidf(rl.clegg(), "abc"), TypeError,
     "omega must be real numbers"),
    ("hosidf n = 0", lambda: rl.hosidf(rl.clegg(), [1.0], n=0), ValueError,
     "n must be a positive integer harmonic order; got 0"),
    ("hosidf n = 1.5", lambda: rl.hosidf(rl.clegg(), [1.0], n=1.5), ValueError,
     "n must be a positive integer.*1.5"),
    ("hz_to_rad string", lambda: units.hz_to_rad("10"), TypeError, "f_hz must be real"),
    # -- reset elements ---------------------------------------------------------------------
    ("ResetElement non-square A_R", lambda: rl.ResetElement(np.ones((1, 2)), 1, 1, 0, 0),
     ValueError, "A_R must be square"),
    ("ResetElement B_R shape", lambda: rl.ResetElement(-1.0, [1.0, 2.0], 1.0, 0.0, 0.0),
     ValueError, r"B_R must have shape \(1, 1\)"),
    ("ResetElement |gamma| > 1", lambda: rl.ResetElement(-1.0, 1.0, 1.0, 0.0, 1.5), ValueError,
     r"\|gamma\| <= 1"),
    ("ResetElement NaN D_R", lambda: rl.ResetElement(-1.0, 1.0, 1.0, np.nan, 0.0), ValueError,
     "D_R must be finite"),
    ("hosidf unstable flow", lambda: rl.hosidf(rl.ResetElement(50.0, 1.0, 1.0, 0.0, 0.5),
                                               [1.0, 10.0]), ValueError,
     "no periodic steady state"),
    ("hosidf gamma = -1 on an integrator", lambda: rl.hosidf(rl.clegg(-1.0), [1.0]), ValueError,
     "no periodic steady state"),
    ("CgLp omega_f <= omega_l", lambda: rl.CgLp.from_corners(10.0, 5.0, 0.0), ValueError,
     "omega_f must be > omega_l"),
    ("CgLp gamma = -1", lambda: rl.CgLp.from_corners(10.0, 50.0, -1.0), ValueError,
     r"gamma must be in \(-1, 1\]"),
    ("design_cglp unreachable lead", lambda: rl.design_cglp(np.deg2rad(80), 100.0, 50.0, 0.0),
     ValueError, "not reachable"),
    # -- linear blocks ----------------------------------------------------------------------
    ("notch Q <= 0", lambda: rl.notch(100.0, 0.0, 1.0), ValueError, "q_num must be > 0"),
    ("nrc negative corner", lambda: rl.nrc(1.0, -5.0), ValueError, "omega_a must be > 0"),
    ("fit_rational lengths", lambda: rl.fit_rational([1.0, 2.0, 3.0], [1.0, 2.0]), ValueError,
     "response must have omega's 3 points"),
    ("fit_rational order", lambda: rl.fit_rational([1.0, 2.0, 3.0], [1, 1, 1], order=0),
     ValueError, "order must be an integer in 1..8"),
    ("evaluate a string", lambda: rl.evaluate("G", [1.0]), TypeError,
     "sys must be a python-control LTI or callable"),
    ("FRD outside its range", lambda: rl.lti.frd_response(
        ct.frd([1.0, 1.0], [1.0, 2.0]), [5.0]), ValueError, "outside the measured range"),
    # -- loops ------------------------------------------------------------------------------
    ("DualLoop tracking not a system", lambda: _loop(tracking="C"), TypeError,
     "tracking must be a python-control LTI"),
    ("DualLoop non-proper tracking", lambda: _loop(tracking=ct.tf([1.0, 0.0, 0.0], [1.0, 1.0])),
     ValueError, "tracking must be proper"),
    ("DualLoop discrete-time damping", lambda: _loop(damping=ct.tf([1.0], [1.0, 0.5], 0.01)),
     ValueError, "damping must be continuous-time"),
    ("DualLoop MIMO plant", lambda: _loop(plant=ct.rss(2, 2, 2)), ValueError,
     "plant must be SISO"),
    ("DualLoop shaping without reset", lambda: _loop(reset=None, shaping=ct.tf([1], [1, 1])),
     ValueError, "shaping needs a reset element"),
    ("DualLoop unstable", lambda: _loop(tracking=rl.pi_controller(-50.0, 10.0)),
     rl.UnstableLoopError, "unstable"),
    ("margins no crossover", lambda: _loop().margins(hz_to_rad(np.geomspace(1e3, 2e3, 10))),
     ValueError, "does not cross 0 dB"),
    ("margins decreasing grid", lambda: margins.loop_margins(W[::-1], np.ones(W.size)),
     ValueError, "strictly increasing"),
    ("bandwidth negative band", lambda: _loop().bandwidth(W, band_db=-3.0), ValueError,
     "band_db must be > 0"),
    ("pseudo-sensitivity 1 sample per period",
     lambda: _loop().pseudo_sensitivity(W[:5], samples_per_period=1), ValueError,
     "samples_per_period must be an integer >= 36"),
    ("pseudo-sensitivity 0 harmonics", lambda: _loop().pseudo_sensitivity(W[:5], n_harmonics=0),
     ValueError, "n_harmonics must be a positive integer"),
    # -- plants and files -------------------------------------------------------------------
    ("Mode zeta >= 1", lambda: rl.Mode(100.0, 1.5, 1.0), ValueError, r"zeta must be in \(0, 1\)"),
    ("ModalPlant negative delay", lambda: rl.ModalPlant(1.0, -1e-3, 100.0, (rl.Mode(10, .1, 1),)),
     ValueError, "delay must be >= 0"),
    ("plant JSON truncated", lambda tmp: rl.load_plant(_write(tmp, '{"gain": 0.5, "del')),
     ValueError, r"plant\.json: not valid JSON"),
    ("plant JSON empty", lambda tmp: rl.load_plant(_write(tmp, "")), ValueError,
     r"plant\.json: not valid JSON"),
    ("plant JSON gain abc", lambda tmp: rl.load_plant(_write(tmp, json.dumps(
        {**GOOD_PLANT, "gain": "abc"}))), ValueError, r"plant\.json: .*gain.*'abc'"),
    ("plant JSON missing modes", lambda tmp: rl.load_plant(_write(tmp, json.dumps(
        {k: v for k, v in GOOD_PLANT.items() if k != "modes"}))), ValueError,
     r"plant\.json: .*modes"),
    ("plant file missing", lambda tmp: rl.load_plant(tmp / "nope.json"), FileNotFoundError,
     "no plant data at"),
    # -- simulation -------------------------------------------------------------------------
    ("sine above Nyquist", lambda: rl.sine_reference(hz_to_rad(1000), 1, 0.1, dt=2e-3),
     ValueError, "below the Nyquist frequency 250 Hz"),
    ("triangle dt = 0", lambda: rl.triangle_reference(10.0, 1.0, 0.1, 0.0), ValueError,
     "dt must be > 0"),
    ("harmonic above Nyquist", lambda: rl.harmonic(_result(), hz_to_rad(20000.0)), ValueError,
     "below the Nyquist frequency"),
    ("harmonic unknown signal", lambda: rl.harmonic(_result(), hz_to_rad(50.0), signal="x"),
     ValueError, "signal must be one of"),
    ("resets of a linear loop", lambda: rl.mean_resets_per_period(_result(True), 300.0),
     ValueError, "linear loop"),
    ("simulate without dt", lambda: rl.simulate(_loop(), np.zeros(10)), ValueError,
     "dt is required"),
    ("simulate NaN reference", lambda: rl.simulate(_loop(), [0.0, np.nan, 1.0], DT), ValueError,
     r"reference must be finite; got nan"),
    ("simulate 2-D reference", lambda: rl.simulate(_loop(), np.zeros((2, 5)), DT), ValueError,
     "reference must be 1-D"),
    ("simulate negative seed", lambda: rl.simulate(_loop(), np.zeros(10), DT, noise_std=1.0,
                                                   seed=-1), ValueError,
     "seed must be None or an integer >= 0; got -1"),
    ("simulate negative noise", lambda: rl.simulate(_loop(), np.zeros(10), DT, noise_std=-1.0),
     ValueError, "noise_std must be >= 0"),
    ("simulate_many loop count", lambda: rl.simulate_many([_loop(), _loop()], np.zeros((3, 5)),
                                                         DT), ValueError,
     "loops must be one loop or a sequence of 3"),
    ("discretise improper plant", lambda: rl.discretise(_loop(plant=ct.tf([1.0, 1.0], [1.0, 2.0])),
                                                       DT), ValueError,
     "plant must be strictly proper"),
    ("measure above Nyquist", lambda: rl.measure_responses(_loop(), [hz_to_rad(2e4)], dt=DT),
     ValueError, "below the Nyquist frequency"),
    ("tracking periods 0", lambda: rl.tracking_rms(_loop(), 100.0, 1.0, periods=0, dt=DT),
     ValueError, "periods must be an integer >= 1; got 0"),
    # -- signals ----------------------------------------------------------------------------
    ("rms empty", lambda: signals.rms([]), ValueError, "x must be a non-empty 1-D array"),
    ("fourier NaN", lambda: signals.fourier_coefficient([np.nan, 1.0], [0.0, 1.0], 1.0),
     ValueError, "x must be finite; got nan"),
    ("fourier omega -1", lambda: signals.fourier_coefficient([1.0, 1.0], [0.0, 1.0], -1.0),
     ValueError, "omega must be > 0"),
    ("sign changes NaN", lambda: signals.count_sign_changes([np.nan, 1.0, -1.0]), ValueError,
     "x must be finite; got nan"),
    ("steady window too short", lambda: signals.steady_window(10, DT, 1.0), ValueError,
     "holds no whole period"),
    ("coherent window periods 0", lambda: signals.coherent_window([100.0], [0], DT), ValueError,
     "periods must be integers >= 1"),
    # -- the paper suite --------------------------------------------------------------------
    ("paper_spec 8", lambda: paper_spec(8), ValueError, "case must be an integer 1..7; got 8"),
    ("paper_spec '3'", lambda: paper_spec("3"), ValueError,
     "case must be an integer 1..7; got '3'"),
    ("paper_case plant string", lambda: paper_case(1, plant="x"), TypeError,
     "plant must be a python-control LTI or a plant object; got str"),
    ("runner gamma without design", lambda: check_parameters("cglp_hosidf", {"gamma": 0.9}),
     ParameterError, "has no effect without"),
    ("runner None-default type", lambda: check_parameters("cglp_hosidf", {"phi_l_deg": "x"}),
     ParameterError, r"phi_l_deg.*must be list\[float\] \| None"),
    ("runner unequal lists", lambda: check_parameters(
        "cglp_hosidf", {"phi_l_deg": [12.0, 14.0], "f_l_hz": [220.0], "f_c_hz": [300.0]}),
     ParameterError, "lists of one length"),
    ("runner missing f_l_hz", lambda: check_parameters(
        "cglp_hosidf", {"phi_l_deg": [12.0], "f_c_hz": [300.0]}), ParameterError,
     "go together"),
]


@pytest.mark.slow
@pytest.mark.parametrize("call, exc, pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_clearly(call, exc, pattern, tmp_path):
    with pytest.raises(exc, match=pattern):
        call(tmp_path) if call.__code__.co_argcount else call()


def test_the_table_is_long_enough():
    assert len(CASES) >= 40


def test_every_surface_has_its_table_and_the_kinds_are_distinct():
    """The kinds of every surface, this table and the four beside it (numeric types, files,
    command lines, scale and sampling), run by their own modules: at least 120 in all, no
    id twice."""
    import test_bad_input_cli
    import test_bad_input_files
    import test_bad_input_numeric
    import test_bad_input_scale

    tables = {"general": CASES, "numeric": test_bad_input_numeric.CASES,
              "files": test_bad_input_files.CASES, "cli": test_bad_input_cli.CASES,
              "scale": test_bad_input_scale.CASES}
    ids = [c[0] for table in tables.values() for c in table]
    assert len(ids) >= 120 and all(len(t) >= 15 for t in tables.values())
    assert len(set(ids)) == len(ids), sorted({i for i in ids if ids.count(i) > 1})
    assert len(test_bad_input_cli.COMMANDS) >= 4 * 5  # each command, several kinds each
