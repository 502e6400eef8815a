"""Frequency-domain speed: the library against a plain numpy evaluation of the same quantities.

The paper's seven cases on the calibrated plant, 10,000 log-spaced frequencies from 1 Hz to
5 kHz: the pseudo-sensitivity (9 harmonics, 1024 samples per period) and the describing-
function set ``H_1, H_3, L_1, S_1, S_3, T_1``, by the library and by
``numpy_reference.py`` (written from the formulas, independent of the library's code).
Each round uses fresh copies of the loops (a DualLoop remembers block responses). The
numbers are checked equal (to rounding; resets per period exactly); the module prints the
times and ratios. ``make bench`` runs it.

One frequency at a time (a crossing refined point by point, the scorecard's robustness grid):
:func:`resetlab.lti.evaluate` of Case 7's tracking controller at 2,000 single frequencies
against python-control's own call on the same points, the same numbers (evaluate checks the
frequencies and that the response is finite; python-control's call checks neither).
"""

import copy

import numpy as np
import numpy_reference as ref
import pytest

from resetlab.lti import evaluate
from resetlab.paper import paper_case
from resetlab.units import hz_to_rad

W = hz_to_rad(np.geomspace(1.0, 5000.0, 10_000))
POINTS = [np.array([w]) for w in hz_to_rad(np.geomspace(1.0, 5000.0, 2_000))]


@pytest.fixture(scope="module")
def setup():
    loops = [paper_case(k) for k in range(1, 8)]
    data = [ref.LoopData(lp) for lp in loops]
    times = {}
    yield loops, data, times
    print(f"\n\nThe 7 paper cases, {W.size:,} frequencies (best of the rounds):")
    for what in ("pseudo-sensitivity", "H_1, H_3, L_1, S_1, S_3, T_1"):
        lib, npy = times.get(("library", what)), times.get(("numpy", what))
        if lib and npy:
            print(f"  {what:30s} library {lib:8.3f} s   plain numpy {npy:8.3f} s   "
                  f"library / numpy = {lib / npy:.2f}")
    lib, pc = times.get(("library", "points")), times.get(("python-control", "points"))
    if lib and pc:
        print(f"  {len(POINTS):,} single frequencies, Case 7's C_t: library evaluate {lib:.4f} s"
              f"   python-control's call {pc:.4f} s   library / python-control = {lib / pc:.2f}")


def _fresh(loops):
    return [copy.copy(lp) for lp in loops]  # a copy does not carry the remembered responses


def _library_set(loops):
    return [{"H1": lp.reset_hosidf(W, 1), "H3": lp.reset_hosidf(W, 3), "L1": lp.open_loop(W, 1),
             "S1": lp.sensitivity(W, 1), "S3": lp.sensitivity(W, 3),
             "T1": lp.complementary(W, 1)} for lp in _fresh(loops)]


def _library_pseudo(loops):
    return [lp.pseudo_sensitivity(W) for lp in _fresh(loops)]


def test_frequency_set_library(benchmark, setup):
    loops, data, times = setup
    _library_set(loops)
    got = benchmark.pedantic(_library_set, args=(loops,), rounds=7, iterations=1)
    times[("library", "H_1, H_3, L_1, S_1, S_3, T_1")] = benchmark.stats.stats.min
    for lib, d in zip(got, data, strict=True):
        want = ref.frequency_set(d, W)
        for key, value in lib.items():
            np.testing.assert_allclose(value, want[key], rtol=1e-12, atol=1e-300, err_msg=key)


def test_frequency_set_numpy(benchmark, setup):
    _, data, times = setup
    benchmark.pedantic(lambda: [ref.frequency_set(d, W) for d in data], rounds=7, iterations=1)
    times[("numpy", "H_1, H_3, L_1, S_1, S_3, T_1")] = benchmark.stats.stats.min


def test_pseudo_sensitivity_library(benchmark, setup):
    loops, data, times = setup
    _library_pseudo(loops[:1])
    got = benchmark.pedantic(_library_pseudo, args=(loops,), rounds=3, iterations=1)
    times[("library", "pseudo-sensitivity")] = benchmark.stats.stats.min
    for ps, d in zip(got, data, strict=True):
        want = ref.pseudo_sensitivity(d, W[::10])  # a tenth of the grid: the reference is slow
        np.testing.assert_allclose(ps.S[:, ::10], want["S"], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ps.magnitude[::10], want["magnitude"], rtol=1e-12)
        np.testing.assert_array_equal(ps.resets_per_period[::10], want["resets_per_period"])
        np.testing.assert_allclose(ps.sigma2[::10], want["sigma2"], rtol=1e-9, atol=1e-15)


def test_pseudo_sensitivity_numpy(benchmark, setup):
    _, data, times = setup
    benchmark.pedantic(lambda: [ref.pseudo_sensitivity(d, W) for d in data], rounds=1,
                       iterations=1)
    times[("numpy", "pseudo-sensitivity")] = benchmark.stats.stats.min


def test_single_frequencies_library(benchmark, setup):
    loops, _, times = setup
    c_t = loops[6].tracking
    got = benchmark.pedantic(lambda: [evaluate(c_t, w) for w in POINTS], rounds=5, iterations=1)
    times[("library", "points")] = benchmark.stats.stats.min
    np.testing.assert_array_equal(np.concatenate(got),
                                  np.concatenate([c_t(1j * w, warn_infinite=False)
                                                  for w in POINTS]))


def test_single_frequencies_python_control(benchmark, setup):
    loops, _, times = setup
    c_t = loops[6].tracking
    benchmark.pedantic(lambda: [c_t(1j * w, warn_infinite=False) for w in POINTS], rounds=5,
                       iterations=1)
    times[("python-control", "points")] = benchmark.stats.stats.min
