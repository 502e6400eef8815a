"""Calibration speed: the inner loop's poles by the modal plant's own closed-loop state matrix
(``resetlab.paper.calibration.inner_loop_poles``, what the fit evaluates at every step) against
python-control's ``feedback`` of the plant's realisation (made anew) and the NRC filter, in one
process.

The stored stage and the default start, the delay by its order-8 Pade approximation. The poles
are checked equal (to 1e-9 of the largest); the module prints the times and the ratio.
``make bench`` runs it.
"""

import control as ct
import numpy as np
import pytest

from resetlab.paper import calibration, load_stage
from resetlab.paper.cases import F_FIRST_RESONANCE_HZ, NRC_N
from resetlab.units import hz_to_rad

PLANTS = (load_stage(), calibration.default_start())


def _python_control(plant):
    """The poles by python-control alone, every part made anew (as at a fit's new point: the
    plant's own realisation keeps its parts for the same values)."""
    w_a = NRC_N * hz_to_rad(F_FIRST_RESONANCE_HZ)
    c_d = ct.ss(ct.tf([1.0 / plant.gain, -w_a / plant.gain], [1.0, w_a]))
    modal = ct.ss(sum((m._tf() for m in plant.modes), ct.tf([0.0], [1.0])))
    lag = ct.ss(ct.tf([plant.omega_lag], [1.0, plant.omega_lag]))
    pade = ct.ss(ct.tf(*ct.pade(plant.delay, 8)))
    return ct.feedback(ct.ss(pade * ct.ss(plant.gain * modal * lag)), c_d).poles()


@pytest.fixture(scope="module")
def times():
    out = {}
    yield out
    if len(out) == 2:
        print(f"\n\nInner-loop poles of {len(PLANTS)} plants (best of the rounds): state matrix "
              f"{1e3 * out['matrix']:.3f} ms, python-control feedback {1e3 * out['ct']:.3f} ms, "
              f"feedback / state matrix = {out['ct'] / out['matrix']:.1f}")


def test_inner_loop_poles_by_the_state_matrix(benchmark, times):
    got = benchmark.pedantic(lambda: [calibration.inner_loop_poles(p, 8) for p in PLANTS],
                             rounds=50, iterations=5)
    times["matrix"] = benchmark.stats.stats.min
    for poles, plant in zip(got, PLANTS, strict=True):
        ref = _python_control(plant)
        assert max(np.abs(ref - p).min() for p in poles) <= 1e-9 * np.abs(ref).max()


def test_inner_loop_poles_by_python_control(benchmark, times):
    benchmark.pedantic(lambda: [_python_control(p) for p in PLANTS], rounds=50, iterations=5)
    times["ct"] = benchmark.stats.stats.min
