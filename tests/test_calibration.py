"""Calibration of the plant against Table VI."""

import dataclasses

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose

from resetlab.paper import calibrate_plant, load_stage
from resetlab.paper import calibration as cal
from resetlab.paper import results as ex
from resetlab.paper.cases import F_FIRST_RESONANCE_HZ, NRC_N
from resetlab.units import hz_to_rad


@pytest.fixture(scope="module")
def stored():
    return load_stage()


@pytest.mark.slow
def test_stored_plant_meets_table_vi(stored):
    cells = cal.model_cells(stored)
    targets = cal.table_vi_targets()
    within = [abs(cells[k] - v) <= tol for k, (v, tol, _) in targets.items()]
    # at least 80 % of the 28 cells (expected/plant.csv: table_vi_at_least_80pct_within_tolerance)
    assert len(within) == 28 and sum(within) >= 0.8 * 28
    # every miss is an excluded cell (first-harmonic contradiction), none is a fitted cell
    misses = {k for k, ok in zip(targets, within, strict=True) if not ok}
    assert misses <= set(cal.EXCLUDED_CELLS)
    assert cal.inner_loop_min_damping(stored) >= cal.MIN_INNER_DAMPING - 1e-4


@pytest.mark.parametrize("delay_s", [0.0, None])
def test_inner_loop_poles_are_python_control_s_feedback(stored, delay_s):
    """The fit's closed-loop state matrix against python-control's feedback of the plant's
    realisation and the NRC filter: the same poles (to 1e-9 of the largest), for the stored
    plant, a delay-free one and plants drawn across the bounds (some inner loops unstable)."""
    rng = np.random.default_rng(3)
    plants = [stored] + [cal._plant(cal._LOWER + (cal._UPPER - cal._LOWER) * rng.uniform(size=11))
                         for _ in range(6)]
    w_a = NRC_N * hz_to_rad(F_FIRST_RESONANCE_HZ)
    signs = set()
    for plant in plants:
        if delay_s is not None:
            plant = dataclasses.replace(plant, delay=delay_s)
        c_d = ct.ss(ct.tf([1.0 / plant.gain, -w_a / plant.gain], [1.0, w_a]))
        ref = ct.feedback(plant.realisation(8), c_d).poles()
        got = cal.inner_loop_poles(plant, 8)
        assert got.size == ref.size
        scale = np.abs(ref).max()
        assert max(np.abs(ref - p).min() for p in got) <= 1e-9 * scale
        assert max(np.abs(got - p).min() for p in ref) <= 1e-9 * scale
        signs.add(cal.inner_loop_min_damping(plant) > 0)
    # with the delay, stable and unstable inner loops are both checked; without, all are stable
    assert signs == ({True} if delay_s == 0.0 else {True, False})


def test_excluded_cells_are_the_known_deviations():
    known = {(e.quantity, e.case) for s in ("open_loop", "closed_loop") for e in ex.load_expected(s)
             if e.artefact == "Table VI" and e.known_deviation}
    assert known == set(cal.EXCLUDED_CELLS)


def test_case5_contradiction_is_plant_independent():
    # the 20 deg CgLp's |H_1| never exceeds the 15 deg one's near the crossover, with or without
    # shaping, while its phase lead is several degrees larger: no plant can give omega_b(5) > (4)
    c = cal.case5_contradiction()
    for pair in c.values():
        assert pair["max_gain_difference_db"] < 0
        assert pair["min_phase_difference_deg"] > 3.0


@pytest.mark.slow
def test_grid_evaluation_matches_refined_analysis(stored):
    ev = cal._Evaluator(stored)
    fast = ev.cells(stored)
    exact = cal.model_cells(stored)
    tol = {k: t for k, (_, t, _) in cal.table_vi_targets().items()}
    # interpolation on a 0.26 % grid: far inside the tolerances (seen below 1e-3 of them)
    for k in exact:
        assert abs(fast[k] - exact[k]) < 1e-2 * tol[k], k


@pytest.mark.slow
def test_calibration_reproduces_stored_parameters(stored):
    """One start from the default point lands on the stored optimum (not started from it)."""
    result = calibrate_plant(n_starts=1, max_nfev=60)
    assert_allclose(result.plant.gain, stored.gain, rtol=1e-3)
    assert_allclose(result.plant.delay, stored.delay, rtol=2e-2)  # tau trades with the lag
    new = {(c.quantity, c.case): c.model for c in result.cells}
    old = cal.model_cells(stored)
    for c in result.cells:
        assert abs(new[c.quantity, c.case] - old[c.quantity, c.case]) < 0.05 * c.tolerance


@pytest.mark.slow
def test_calibration_warns_when_it_stops_early():
    with pytest.warns(RuntimeWarning, match="did not converge"):
        cal.calibrate_plant(n_starts=1, max_nfev=1)


@pytest.mark.slow
def test_sensitivity_signs(stored):
    s = cal.parameter_sensitivity(stored, 1.1)
    # more gain: higher crossover, less gain margin; a longer delay: lower crossover
    assert all(s["gain"][("omega_b", k)] > 0 and s["gain"][("gm", k)] < 0 for k in range(1, 8))
    assert all(s["delay"][("omega_b", k)] < 0 for k in range(1, 8))
    # the gain margin scales exactly with 1/K: +10 % gain is -0.83 dB
    assert_allclose(s["gain"][("gm", 1)], -20 * np.log10(1.1), atol=1e-6)
