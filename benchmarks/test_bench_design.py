"""The automatic design's evaluations per second: serially, through the previous route, and
on a local cluster of two worker processes (``make design``'s).

One fixed set of design points (a DE-like population: the first generation of the full
search's box, seeded, with Case 7 first) is evaluated three ways, and the Evaluations are
checked equal to each other:

- the search's objective, serially in this process;
- the previous route of the same objective: the loop discretised in full for every point
  (no block memory, :func:`resetlab.sim.discretise`) and the resets counted from the whole
  frequency-response measurement (:func:`resetlab.measure_responses`, its Fourier analysis
  included), as the search did before its screening was made cheaper;
- the objective spread by :func:`resetlab.sweep.sweep` over a ``LocalCluster`` of two
  single-threaded worker processes (started before timing, as ``make design`` starts it
  once for the whole search).

The module prints the rates and the ratios. ``make bench`` runs it.
"""

import numpy as np
import pytest
from rates import print_rates

from resetlab import discretise, measure_responses
from resetlab.paper import SAMPLE_TIME, load_stage
from resetlab.paper.autodesign import BUDGETS, _Objective
from resetlab.paper.design_space import case7_parameters
from resetlab.sweep import executor

#: Points evaluated per round (a full-budget generation is 8 x 11 = 88).
N_POINTS = 44


class PreviousObjective(_Objective):
    """The objective with its simulated check as it was: the loop discretised in full and the
    resets taken from :func:`resetlab.measure_responses`."""

    def _simulated(self, loop):
        (m,) = measure_responses(discretise(loop, SAMPLE_TIME), self.omega_sim, settle=0.15)
        return m.resets_per_period


def _key(evaluations):
    return [(e.reason, e.cost, e.k_p, e.resets_max, e.resets_share) for e in evaluations]


@pytest.fixture(scope="module")
def setup():
    b = BUDGETS["full"]
    plant = load_stage()
    objective = _Objective(plant, b["n_margins"], b["n_resets"], b["n_simulated"])
    rng = np.random.default_rng(0)
    xs = [objective.coordinates(case7_parameters())] + [
        np.array([rng.uniform(lo, hi) for lo, hi in objective.bounds()])
        for _ in range(N_POINTS - 1)]
    objective.evaluate(xs[0])  # the kernel compiled (or loaded) before timing
    rates, notes = {}, []
    yield objective, xs, rates, notes
    print_rates(f"Automatic design (resetlab.paper.autodesign), {len(xs)} points of the full "
                "search's box per round (Case 7 first), on its grids:", rates, notes,
                "objective, serially", 48)


def test_objective_serially(benchmark, setup):
    objective, xs, rates, notes = setup
    evs = benchmark.pedantic(lambda: [objective.evaluate(x) for x in xs], rounds=3,
                             iterations=1)
    rates["objective, serially"] = len(xs) / benchmark.stats.stats.min
    reasons = {}
    for e in evs:
        reasons[e.reason or "feasible"] = reasons.get(e.reason or "feasible", 0) + 1
    notes.append("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(reasons.items())))


def test_previous_route(benchmark, setup):
    objective, xs, rates, _ = setup
    previous = PreviousObjective(objective.plant, objective.omega.size,
                                 objective.omega_resets.size, objective.omega_sim.size)
    evs = benchmark.pedantic(lambda: [previous.evaluate(x) for x in xs], rounds=3,
                             iterations=1)
    rates["previous route, serially"] = len(xs) / benchmark.stats.stats.min
    assert _key(evs) == _key([objective.evaluate(x) for x in xs])


def test_objective_on_two_worker_processes(benchmark, setup):
    objective, xs, rates, _ = setup
    with executor(workers=2) as run:
        run(objective.evaluate, xs[:4])  # the workers import resetlab and load the kernel
        evs = benchmark.pedantic(lambda: run(objective.evaluate, xs), rounds=3, iterations=1)
    rates["objective, 2 worker processes (resetlab.sweep)"] = (
        len(xs) / benchmark.stats.stats.min)
    assert _key(evs) == _key([objective.evaluate(x) for x in xs])
