"""The multi-objective design's evaluations per second: serially, and on a local cluster of two
worker processes (``make design``'s).

Case 7 at its Table V gain and designs of the committed front (``designs/front.json``, evenly
spaced along it: points such as a converged generation holds) are evaluated by the front's
objective on the full budget's grids (the tracking ratio on the virtual stage, the worst margins
over the plant grid, omega_b), serially in this process and spread by
:func:`resetlab.sweep.sweep` over a ``LocalCluster`` of two single-threaded worker processes
(started before timing). The two give the same results, and each front design's objectives are
the ones its file records. The module prints the rates and their ratio. ``make bench`` runs
it.
"""

import numpy as np
import pytest
from rates import print_rates

from resetlab.paper import load_stage
from resetlab.paper.cases import paper_spec
from resetlab.paper.designs import load_designs
from resetlab.paper.pareto import (
    BUDGETS,
    _box,
    _case7_point,
    _coordinates,
    _FrontObjective,
    _largest_gain,
    paper_tracking,
)
from resetlab.sweep import executor

#: Points evaluated per round (a full-budget generation is 32): Case 7 and 11 front designs.
N_POINTS = 12


def _key(results):
    return [(r[0], r[1], r[2] if isinstance(r[2], str) else tuple(r[2].objectives.vector()))
            for r in results]


@pytest.fixture(scope="module")
def setup():
    plant = load_stage()
    objective = _FrontObjective(plant, BUDGETS["full"], paper_tracking(plant))
    lo, hi = _box()
    p7 = _case7_point()
    first = np.clip(_coordinates(p7, paper_spec(7).tracking.k_p / _largest_gain(objective, p7)),
                    lo, hi)
    points = load_designs().front["points"]
    chosen = [points[i] for i in np.linspace(0, len(points) - 1, N_POINTS - 1).round().astype(int)]
    xs = [first] + [_coordinates(p["parameters"], p["gain_ratio"]) for p in chosen]
    objective(xs[0])  # the kernel compiled (or loaded) before timing
    rates, notes = {}, []
    yield objective, xs, rates, notes, chosen
    print_rates(f"Multi-objective design (resetlab.paper.pareto), {len(xs)} points per round "
                f"(Case 7 and {len(chosen)} designs of designs/front.json), on the full "
                "budget's grids:", rates, notes, "front objective, serially", 52)


def test_front_objective_serially(benchmark, setup):
    objective, xs, rates, notes, chosen = setup
    results = benchmark.pedantic(lambda: [objective(x) for x in xs], rounds=2, iterations=1)
    rates["front objective, serially"] = len(xs) / benchmark.stats.stats.min
    feasible = sum(r[1] == 0.0 for r in results)
    notes.append(f"outcomes: {feasible} feasible, {len(xs) - feasible} rejected")
    for r, p in zip(results[1:], chosen, strict=True):
        o = r[2].objectives
        assert (o.tracking_ratio, o.worst_gm_db, o.worst_pm_deg, o.omega_b_hz) == (
            p["tracking_ratio"], p["worst_gm_db"], p["worst_pm_deg"], p["omega_b_hz"])


def test_front_objective_on_two_worker_processes(benchmark, setup):
    objective, xs, rates, *_ = setup
    with executor(workers=2) as run:
        run(objective, xs[:2])  # the workers import resetlab and load the kernel
        results = benchmark.pedantic(lambda: run(objective, xs), rounds=2, iterations=1)
    rates["front objective, 2 worker processes (resetlab.sweep)"] = (
        len(xs) / benchmark.stats.stats.min)
    assert _key(results) == _key([objective(x) for x in xs])
