"""Case 8 (resetlab.paper.autodesign): the design meets every constraint by routes the search
does not use, the constraint checker tells the paper's cases apart, the objective gives Case 7
back, and bad input is refused."""

import json
import os
import warnings
from concurrent.futures import ThreadPoolExecutor

import control as ct
import numpy as np
import pytest

import resetlab as rl
from resetlab.loop import DualLoop
from resetlab.lti import shaping_filter
from resetlab.paper import load_stage, paper_case
from resetlab.paper.autodesign import design_case8, evaluate_design
from resetlab.paper.cases import F_FIRST_RESONANCE_HZ, NRC_GAMMA, NRC_N, SAMPLE_TIME, paper_spec
from resetlab.paper.constraints import N_HARMONICS, check_constraints, confirm_by_simulation
from resetlab.paper.design_space import (
    SEARCH_SPACE,
    build_loop,
    case7_parameters,
    check_parameters,
    design_loop,
)
from resetlab.paper.designs import CONFIRM, FILES, SEED, load_designs, write_designs
from resetlab.paper.designs import main as designs_main
from resetlab.paper.results import find_root
from resetlab.paper.spec import load_spec, spec_to_json
from resetlab.units import db_to_mag, hz_to_rad, rad_to_deg, rad_to_hz

W = hz_to_rad(np.geomspace(5.0, 8000.0, 4000))  # not the search's grids
K_P_TABLE_V = paper_spec(7).tracking.k_p
DESIGNS = find_root() / "designs"
DESIGNS_QUICK = DESIGNS / "quick"
#: The committed designs are numpy's AVX2 loops' numbers; the Makefile turns its AVX-512 loops off.
AVX2_HINT = ("" if os.environ.get("NPY_DISABLE_CPU_FEATURES") else
             " (NPY_DISABLE_CPU_FEATURES is not set: on an AVX-512 machine numpy's own loops round "
             "some last bits differently from the committed files'; run the tests with make)")


@pytest.fixture(scope="module")
def stage():
    return load_stage()


@pytest.fixture(scope="module")
def made(stage, tmp_path_factory):
    """One quick ``make design`` (its function, :func:`write_designs`), its evaluations on a
    thread pool of two: the design, the files it wrote, and the sizes of the map's calls."""
    calls = []

    def pool_map(function, items):
        items = list(items)
        calls.append(len(items))
        with ThreadPoolExecutor(2) as pool:
            return list(pool.map(function, items))

    out = tmp_path_factory.mktemp("designs-quick")
    design, paths = write_designs(out, budget="quick", map=pool_map, plant=stage)
    return design, paths, calls


@pytest.fixture(scope="module")
def quick(made):
    return made[0]


# -- the quick design ------------------------------------------------------------------------------
def test_quick_design_meets_the_margins(quick):
    """PM >= 60 deg and GM >= 6 dB on another grid than the search's and the refinement's:
    both crossings are refined by Brent's method, so the grid only has to bracket them."""
    m = quick.loop.margins(W)
    # the refined gain sits on a bound to 1e-7 of the gain; Brent's xtol 1e-12: 1e-6 deg/dB
    assert rad_to_deg(m.phase_margin) >= 60.0 - 1e-6
    assert 20 * np.log10(m.gain_margin) >= 6.0 - 1e-6
    assert m.omega_b == pytest.approx(quick.margins.omega_b, rel=1e-9)


def test_quick_design_meets_the_sensitivity_peak(quick):
    """max |S_er,1| <= 6 dB on a dense scan around the peak (20,001 points over +-5 %) and on
    a coarse one over the whole band."""
    f0 = quick.check.f_s_peak_hz
    dense = hz_to_rad(np.geomspace(f0 / 1.05, f0 * 1.05, 20001))
    # the refinement is a bounded scalar search to xatol 1e-9 in log frequency: the peak found
    # and the dense scan agree to 1e-7 in |S|
    assert np.abs(quick.loop.sensitivity(dense)).max() <= db_to_mag(6.0) * (1 + 1e-7)
    assert np.abs(quick.loop.sensitivity(W)).max() <= db_to_mag(6.0) * (1 + 1e-7)


def test_quick_design_resets_twice(quick):
    """Two resets per period over 20-300 Hz: predicted on 200 points (not the 16 or 120 of the
    search and the check) and simulated (the design's own confirmation, 40 frequencies)."""
    ps = quick.loop.pseudo_sensitivity(hz_to_rad(np.geomspace(20.0, 300.0, 200)), N_HARMONICS)
    assert ps.resets_per_period.max() == 2
    sim = quick.simulation
    assert sim.two_resets and sim.f_hz.size == 40
    np.testing.assert_array_equal(sim.resets_per_period, 2.0)
    assert sim.f_hz.min() == pytest.approx(20.0, rel=1e-3)
    assert sim.f_hz.max() == pytest.approx(300.0, rel=1e-3)


def test_quick_design_is_stable_and_consistent(quick, stage):
    quick.loop.check_stable()
    assert quick.check.ok and quick.resets_max == 2
    # the searched parameters rebuild the design's loop by the public route (build_loop)
    rebuilt = build_loop(quick.parameters, quick.k_p, stage)
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 200))
    np.testing.assert_allclose(rebuilt.open_loop(w), quick.loop.open_loop(w), rtol=1e-12)
    # the bound that stops k_p is named, with its slack under 0.05 deg / 0.02 dB: a predicted
    # margin, or, where the measured margins lowered the gain (make design's confirm =
    # "margins"; the gain bisected to 0.1 %, a few thousandths of a dB), the measured one
    # nearest its bound
    sim = quick.simulation
    slack = {"pm": sim.pm_deg - 60.0, "gm": sim.gm_db - 6.0, "s_peak": 6.0 - sim.s_peak_db}
    nearest = min(slack, key=slack.get)
    within = {"pm": 0.05, "gm": 0.02, "s_peak": 0.02}
    assert (set(quick.binding) & {"pm", "gm", "s_peak"}
            or (f"measured {nearest}" in quick.binding
                and 0 <= slack[nearest] < within[nearest]))
    h = quick.history
    # DE: a population of 3 x 11, once to start and once per generation; then the polish
    assert h.evaluations == 33 * (1 + h.generations) + h.polish_evaluations
    assert h.budget == "quick" and len(h.best_cost) == h.generations


def test_the_design_is_a_controller_file_that_rebuilds_its_loop(quick, stage, tmp_path):
    """The design's controller, written and read back as a file, is its loop bit for bit; and
    its blocks built by hand (design_cglp, shaping_filter, Eq. 14-15, the paper's NRC) give
    the same loop to rounding."""
    c = quick.controller
    path = tmp_path / "case8.json"
    path.write_text(spec_to_json(c))
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 300))
    again = load_spec(path).loop(stage)
    for n in (1, 3):
        assert np.array_equal(again.open_loop(w, n), quick.loop.open_loop(w, n))
    # Case 7 but for the searched blocks
    case7 = paper_spec(7)
    assert (c.damping, c.tracking.f_i_hz, c.tracking.notches[1], c.tracking.f_lpf_hz) == (
        case7.damping, case7.tracking.f_i_hz, case7.tracking.notches[1], case7.tracking.f_lpf_hz)
    assert (c.damping.gamma, c.damping.f_a_hz) == (NRC_GAMMA, NRC_N * F_FIRST_RESONANCE_HZ)
    p, r, sh, n1 = quick.parameters, c.reset, c.shaping, c.tracking.notches[0]
    assert (r.phase_lead_deg, r.f_c_hz, r.gamma) == (p["phase_lead_deg"], p["f_c_hz"], p["gamma"])
    assert r.f_l_hz == pytest.approx(p["f_l_ratio"] * p["f_c_hz"], rel=1e-15)
    assert (n1.f_hz, n1.q_num, n1.q_den, c.tracking.k_p) == (p["f_N1_hz"], p["Q_11"], p["Q_12"],
                                                             quick.k_p)
    cg = rl.design_cglp(np.deg2rad(r.phase_lead_deg), hz_to_rad(r.f_c_hz), hz_to_rad(r.f_l_hz),
                        r.gamma)
    cs = shaping_filter(cg.reset_element.base_linear, hz_to_rad(sh.f_L_hz), hz_to_rad(sh.f_H_hz),
                        sh.lam, sh.Q, fit_order=2)
    t = c.tracking
    c_t = rl.pi_controller(t.k_p, hz_to_rad(t.f_i_hz))
    for n in t.notches:
        c_t = c_t * rl.notch(hz_to_rad(n.f_hz), n.q_num, n.q_den)
    c_t = c_t * rl.lowpass(hz_to_rad(t.f_lpf_hz))
    w_a = hz_to_rad(NRC_N * F_FIRST_RESONANCE_HZ)
    nrc = ct.tf([NRC_GAMMA / stage.dc_gain, -NRC_GAMMA / stage.dc_gain * w_a], [1.0, w_a])
    loop = DualLoop(stage, nrc, cg.linear_part * c_t, cg.reset_element, cs)
    np.testing.assert_allclose(loop.open_loop(w), quick.loop.open_loop(w), rtol=1e-9)


def test_the_map_is_used_and_changes_nothing(made):
    """DE runs with updating='deferred': every evaluation of the search and of the
    constrained baseline went through the map (a thread pool here), and what it wrote is
    the committed quick design, which `make design` makes serially (the next test)."""
    design, _, calls = made
    assert calls and sum(calls) > design.history.evaluations  # the constrained baseline too


def test_make_design_reproduces_the_committed_quick_files(made):
    """`make design` with the committed seed rebuilds designs/quick/ byte for byte (the full
    search, minutes long, is too long for a test: the quick one runs the same code on
    coarser grids and a smaller population), and the files say what made them."""
    _, paths, _ = made
    committed = {n for n in FILES if (DESIGNS_QUICK / n).exists()}
    assert sorted(p.name for p in paths) == sorted(committed)
    assert set(FILES) - committed <= {"case9.json"}  # written where a Case 9 was confirmed
    for p in paths:
        assert p.read_bytes() == (DESIGNS_QUICK / p.name).read_bytes(), f"{p.name}{AVX2_HINT}"
    record = json.loads((DESIGNS_QUICK / "search.json").read_text())
    assert (record["budget"], record["seed"], record["confirm"]) == ("quick", SEED, CONFIRM)
    makefile = (find_root() / "Makefile").read_text()
    assert "-m resetlab.paper.designs --budget full --seed 0" in makefile
    assert "-m resetlab.paper.designs --budget quick --seed 0" in makefile


@pytest.mark.slow
def test_the_committed_files_load_to_the_searched_loops(stage):
    """Each committed design file (full and quick) loads to the loop the search built from
    its recorded parameters and gain, bit for bit: the CgLp is written by phase lead."""
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 300))
    for folder in (DESIGNS, DESIGNS_QUICK):
        d = load_designs(folder)
        for spec, rec in ((d.case8, d.search["case8"]),
                          (d.case7_constrained, d.search["case7_constrained"])):
            a = spec.loop(stage)
            b = build_loop(rec["parameters"], rec["k_p"], stage)
            for n in (1, 3):
                assert np.array_equal(a.open_loop(w, n), b.open_loop(w, n))
            assert np.array_equal(a.sensitivity(w, 1), b.sensitivity(w, 1))


#: A point of the search's box whose shaping filter has a zero above the Nyquist frequency
#: (about 21 kHz; the sampled loop is feasible).
ABOVE_NYQUIST = {"phase_lead_deg": 23.4886, "f_c_hz": 478.0582, "f_l_ratio": 0.3026,
                 "gamma": 0.3453, "f_L_hz": 304.6144, "f_H_ratio": 2.4753, "lam": 0.1042,
                 "Q": 0.9643, "f_N1_hz": 991.7521, "Q_11": 1.2316, "Q_12": 0.581}


def test_the_search_evaluates_a_block_above_nyquist_without_a_warning(stage):
    """The search's objective simulates such a point sampled and says nothing (a search would
    print a warning per point); discretising the point's loop by itself still warns."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        e = evaluate_design(ABOVE_NYQUIST, stage)
    assert e.feasible and e.simulated_resets_max == 2.0
    assert not [w for w in caught if issubclass(w.category, rl.SamplingWarning)]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rl.discretise(design_loop(stage, check_parameters(ABOVE_NYQUIST), e.k_p), SAMPLE_TIME)
    said = [str(w.message) for w in caught if issubclass(w.category, rl.SamplingWarning)]
    assert any(m.startswith("shaping has a zero at 21") for m in said), said


def test_case7_constrained_refuses_bad_arguments():
    from resetlab.paper.autodesign import case7_constrained

    with pytest.raises(ValueError, match=r"budget must be one of \['full', 'quick'\]"):
        case7_constrained(budget="huge")
    with pytest.raises(TypeError, match="map must be a map-like callable"):
        case7_constrained(map=3)


def test_designs_command_line_refuses_bad_arguments(capsys):
    for argv, match in ((["--budget", "huge"], "invalid choice"),
                        (["--seed", "-1"], "--seed must be >= 0"),
                        (["--workers", "0"], "--workers must be >= 1")):
        with pytest.raises(SystemExit) as exc:
            designs_main(argv)
        assert exc.value.code == 2
        assert match in capsys.readouterr().err


def test_load_designs_names_what_is_missing_or_malformed(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"case8.json: no such design file; `make "
                                                r"design` writes it"):
        load_designs(tmp_path)
    for name in FILES:
        if (DESIGNS_QUICK / name).exists():
            (tmp_path / name).write_bytes((DESIGNS_QUICK / name).read_bytes())
    good_front = (tmp_path / "front.json").read_text()
    (tmp_path / "front.json").write_text('{"schema": "other"}')
    with pytest.raises(ValueError, match="front.json: not a design front record"):
        load_designs(tmp_path)
    front = json.loads(good_front)
    front["case9"]["index"] = len(front["points"])
    (tmp_path / "front.json").write_text(json.dumps(front))
    with pytest.raises(ValueError, match=r"case9.index must be null or the index of a point"):
        load_designs(tmp_path)
    front["case9"]["index"] = 0
    (tmp_path / "front.json").write_text(json.dumps(front))
    (tmp_path / "case9.json").unlink(missing_ok=True)
    with pytest.raises(FileNotFoundError, match=r"case9.json: no such design file, though "
                                                r"front.json picked a Case 9"):
        load_designs(tmp_path)
    (tmp_path / "front.json").write_text(good_front)
    (tmp_path / "search.json").write_text('{"schema": "other"}')
    with pytest.raises(ValueError, match="not a design search record"):
        load_designs(tmp_path)
    record = json.loads((DESIGNS_QUICK / "search.json").read_text())
    record["case8"]["k_p"] = -1.0
    (tmp_path / "search.json").write_text(json.dumps(record))
    with pytest.raises(ValueError, match=r"case8.k_p must be a number > 0; got -1.0"):
        load_designs(tmp_path)


# -- the constraint checker ------------------------------------------------------------------------
@pytest.mark.slow
def test_nine_harmonics_miss_what_the_checker_needs():
    """Case 4 at 20 Hz: the sampled loop resets six times per period; 9 harmonics predict 2,
    N_HARMONICS (31) predict 6."""
    loop, w = paper_case(4), hz_to_rad(np.array([20.0]))
    assert loop.pseudo_sensitivity(w, 9).resets_per_period[0] == 2
    assert loop.pseudo_sensitivity(w, N_HARMONICS).resets_per_period[0] == 6


@pytest.mark.slow
@pytest.mark.parametrize("case, band_hz", [(4, (20.0, 59.6)), (5, (20.0, 96.2))])
def test_checker_rejects_the_unshaped_cases(case, band_hz):
    """Cases 4 and 5 meet PM, GM and |S| but reset more than twice per period (predicted)."""
    c = check_constraints(paper_case(case))
    assert not c.ok and c.violated == ("resets",) and c.resets_max == 6
    # the band on the checker's 120-point grid, to its spacing (2.3 %)
    np.testing.assert_allclose(c.f_multiple_resets_hz, band_hz, rtol=2.5e-2)


@pytest.mark.slow
def test_checker_rejects_case5_at_80_hz_and_simulation_case4():
    """At 80 Hz the prediction flags Case 5 (six resets) but not Case 4; the simulation flags
    both (the paper's Fig. 6), which is why the search counts simulated resets too."""
    w = hz_to_rad(np.array([80.0]))
    assert paper_case(5).pseudo_sensitivity(w, N_HARMONICS).resets_per_period[0] == 6
    assert paper_case(4).pseudo_sensitivity(w, N_HARMONICS).resets_per_period[0] == 2
    sim = confirm_by_simulation(paper_case(4), n_frequencies=20, margins=False)
    assert not sim.two_resets
    near_80 = int(np.argmin(np.abs(np.log(sim.f_hz / 80.0))))
    assert sim.resets_per_period[near_80] == 6.0


@pytest.mark.slow
@pytest.mark.parametrize("case", [6, 7])
def test_checker_accepts_the_shaped_cases(case):
    c = check_constraints(paper_case(case))
    assert c.ok and c.violated == () and c.resets_max == 2 and c.stable
    assert c.pm_deg >= 60.0 and c.gm_db >= 6.0 and c.s_peak_db <= 6.0


@pytest.mark.slow
def test_checker_finds_the_sensitivity_peak_of_case7():
    """Case 7's |S_er,1| peaks at 5.92 dB near the second mode (1185 Hz), not at the first."""
    c = check_constraints(paper_case(7))
    assert c.s_peak_db == pytest.approx(5.915, abs=1e-3)
    assert c.f_s_peak_hz == pytest.approx(1185.5, abs=0.5)


# -- the objective ---------------------------------------------------------------------------------
@pytest.mark.slow
def test_case7_parameters_rebuild_case7():
    """The searched parameters of Case 7 give back Table II's omega_f and Case 7's loop."""
    p = case7_parameters()
    assert set(p) == set(SEARCH_SPACE)
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 500))
    # design_cglp solves omega_f in closed form from a crossover found to xtol 1e-13
    np.testing.assert_allclose(build_loop(p, K_P_TABLE_V).open_loop(w),
                               paper_case(7).open_loop(w), rtol=1e-9)


@pytest.mark.slow
def test_objective_reproduces_case7_omega_b():
    """The objective at Case 7's parameters and Table V's k_p gives Case 7's omega_b
    (305.9 Hz on the calibrated model)."""
    e = evaluate_design(case7_parameters(), k_p=K_P_TABLE_V)
    wb = rad_to_hz(paper_case(7).margins(W).omega_b)
    assert wb == pytest.approx(305.896, abs=1e-3)
    # the search's 1200-point grid interpolates log|L| linearly between samples 0.5 % apart
    # (seen 1e-7 relative); the reference is refined by Brent's method
    assert e.omega_b_hz == pytest.approx(wb, rel=1e-5)
    assert e.feasible and e.gain_limit == "given" and e.cost == pytest.approx(-wb / 1000.0,
                                                                              rel=1e-5)


@pytest.mark.slow
def test_objective_gain_is_the_largest_admissible():
    """With k_p free, Case 7's gain is stopped by the |S| peak: exactly 6 dB on the grid at it,
    above 6 dB at one part in 1e6 more (PM and GM keep slack)."""
    e = evaluate_design(case7_parameters(), n_margins=1200)
    assert e.gain_limit == "s_peak" and e.feasible and e.k_p > K_P_TABLE_V
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 1200))
    L = build_loop(case7_parameters(), 1.0).open_loop(w)
    peak = np.abs(1.0 / (1.0 + e.k_p * L)).max()
    assert peak <= db_to_mag(6.0) and peak == pytest.approx(db_to_mag(6.0), rel=1e-9)
    assert np.abs(1.0 / (1.0 + e.k_p * (1 + 1e-6) * L)).max() > db_to_mag(6.0)


def test_objective_reports_an_unreachable_cglp_as_infeasible():
    p = case7_parameters() | {"phase_lead_deg": 40.0, "f_l_ratio": 1.0}
    e = evaluate_design(p)
    assert not e.feasible and e.reason == "cglp" and e.cost > 1.0


# -- bad input -------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, error, match", [
    ({"budget": "slow"}, ValueError, "budget"),
    ({"budget": None}, ValueError, "budget"),
    ({"seed": -1}, ValueError, "seed"),
    ({"seed": 1.5}, ValueError, "seed"),
    ({"seed": True}, ValueError, "seed"),
    ({"map": 3}, TypeError, "map"),
    ({"confirm": "everything"}, ValueError, "confirm"),
])
def test_design_case8_refuses_bad_arguments(kwargs, error, match):
    with pytest.raises(error, match=match):
        design_case8(**kwargs)


def test_design_case8_refuses_a_bad_plant():
    with pytest.raises(TypeError, match="plant"):
        design_case8("P-621", budget="quick")


@pytest.mark.parametrize("change, error, match", [
    ({"gamma": None}, ValueError, "gamma"),
    ({"f_c_hz": float("nan")}, ValueError, "f_c_hz"),
    ({"Q": -1.0}, ValueError, "Q"),
    ({"f_H_ratio": 0.5}, ValueError, "f_H_ratio"),
    ({"gamma": 1.5}, ValueError, "gamma"),
    ({"omega_l": 1.0}, ValueError, "unknown"),
])
def test_parameters_are_checked(change, error, match):
    p = case7_parameters() | change
    with pytest.raises(error, match=match):
        evaluate_design(p)
    with pytest.raises(error, match=match):
        build_loop(p, 1.0)


@pytest.mark.slow
def test_other_bad_inputs():
    p = case7_parameters()
    with pytest.raises(TypeError, match="parameters"):
        evaluate_design([1.0] * len(p))
    with pytest.raises(ValueError, match="missing"):
        evaluate_design({k: v for k, v in p.items() if k != "lam"})
    with pytest.raises(ValueError, match="k_p"):
        evaluate_design(p, k_p=0.0)
    with pytest.raises(ValueError, match="k_p"):
        build_loop(p, float("inf"))
    with pytest.raises(ValueError, match="n_margins"):
        evaluate_design(p, n_margins=10)
    with pytest.raises(ValueError, match="not reachable"):
        build_loop(p | {"phase_lead_deg": 40.0, "f_l_ratio": 1.0}, 1.0)
    with pytest.raises(ValueError, match="f_H"):
        build_loop(p | {"f_L_hz": 1000.0, "f_H_ratio": 10.0}, 1.0)
    with pytest.raises(TypeError, match="loop"):
        check_constraints("Case 7")
    with pytest.raises(TypeError, match="loop"):
        confirm_by_simulation(None)
    with pytest.raises(ValueError, match="n_frequencies"):
        confirm_by_simulation(paper_case(7), n_frequencies=1)
    with pytest.raises(ValueError, match="dt"):
        confirm_by_simulation(paper_case(7), dt=0.0)
