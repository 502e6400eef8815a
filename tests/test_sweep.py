"""resetlab.sweep: the same results serially, on a Client, on a scheduler address and on a local
cluster; per-item seeds; errors that name the item; a bad scheduler address that fails fast;
clean shutdown; the plant grid and Monte Carlo helpers."""

import importlib
import os
import pickle
import sys
import time

import control as ct
import distributed
import numpy as np
import pytest
from distributed import Client, LocalCluster
from distributed.core import Status

import resetlab as rl
from resetlab.sweep import SweepError, item_seeds, monte_carlo_plants, plant_grid, sweep

sw = importlib.import_module("resetlab.sweep")  # the module, even if resetlab exports a sweep()
DT = 1e-4
CG = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
C = CG.linear_part * rl.pi_controller(0.2, 600.0)
#: A small loop: one mode at 1000 rad/s, a 2-sample delay, the CgLp toy loop's controller.
NOMINAL = rl.ModalPlant(1.0, 2e-4, 2e4, (rl.Mode(1000.0, 0.1, 0.9), rl.Mode(4000.0, 0.05, 0.1)))
W = np.geomspace(10.0, 1e4, 400)


# -- the items (module level: the worker processes import this module to run them) -----------------
def margins_of(plant):
    """Margins of the loop on ``plant`` (frequency domain: python-control and numpy)."""
    m = rl.DualLoop(plant, None, C, reset=CG.reset_element, check_stability=False).margins(W)
    return (m.omega_b, m.phase_margin, m.gain_margin)


def simulated(plant):
    """A short run of the sampled loop on ``plant``: a built, discretised, simulated loop."""
    t, r = rl.sine_reference(150.0, 1.0, 0.05, DT)
    res = rl.simulate(rl.DualLoop(plant, None, C, reset=CG.reset_element), r, dt=DT)
    return (float(np.sqrt(np.mean(res.e ** 2))), int(res.reset_indices.size), float(res.y[-1]))


def noisy_run(item):
    """A Monte Carlo item: a plant variant and a seed for its measurement noise."""
    plant, seed = item
    noise_seed = int(np.random.default_rng(seed).integers(2**63))
    t, r = rl.sine_reference(150.0, 1.0, 0.05, DT)
    res = rl.simulate(rl.DualLoop(plant, None, C, reset=CG.reset_element), r, dt=DT,
                      noise_std=1e-3, seed=noise_seed)
    return float(np.sqrt(np.mean(res.e ** 2)))


def simulated_where(plant):
    """``simulated(plant)``, and the threads the worker's simulation kernel may use."""
    return simulated(plant), os.environ.get("NUMBA_NUM_THREADS")


def fails_on_7(x):
    if x == 7:
        raise ValueError(f"no good: {x}")
    return x * x


def slow_square(x):
    time.sleep(0.05)
    return x * x


# -- the cluster ----------------------------------------------------------------------------------
#: What Dask writes into this process's environment to pass it to its worker processes.
DASK_ENVIRON = ("MALLOC_TRIM_THRESHOLD_", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                "OPENBLAS_NUM_THREADS", "PYTHONHASHSEED", "NUMBA_NUM_THREADS")


@pytest.fixture(scope="module")
def cluster():
    """Two single-threaded worker processes (the sweep's default kind): the items, the plants and
    the loops are pickled to them, as to a remote cluster. (Its HTTP server on a free port: the
    default 8787 may be another cluster's on this machine, and Dask warns then.)"""
    before = {k: os.environ.get(k) for k in DASK_ENVIRON}
    try:
        c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address="127.0.0.1:0")
    finally:  # Dask leaves these in os.environ: the tests that start processes after us would
        for k, v in before.items():  # inherit them (one thread for BLAS, a trimming malloc)
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    with c:
        yield c


@pytest.fixture(scope="module")
def client(cluster):
    with Client(cluster, set_as_default=False) as c:
        yield c


@pytest.fixture(scope="module")
def plants():
    return plant_grid(NOMINAL, first_mode=(0.95, 1.05, 5), gain=(0.9, 1.1, 4))


# -- the same results wherever they are computed --------------------------------------------------
@pytest.mark.parametrize("function", [margins_of, simulated])
def test_the_same_results_serially_on_a_client_and_on_a_scheduler(function, plants, client,
                                                                   cluster):
    assert len(plants) == 20
    serial = [function(p) for p in plants]
    assert sweep(function, plants, workers=1) == serial
    # exact equality (the same floats): the same function on the same input, another process
    assert sweep(function, plants, client=client, progress=False) == serial
    assert sweep(function, plants, client=client, chunk=1, progress=False) == serial
    assert sweep(function, plants, scheduler=cluster.scheduler_address, progress=False) == serial


def test_a_design_search_generation_is_the_same_on_the_cluster(client):
    """The automatic design's objective (resetlab.paper.autodesign, pickled with its plant and
    grids) evaluates a generation on two worker processes to the serial Evaluations, so that
    `make design` finds the same design on any number of workers."""
    from resetlab.paper import load_stage
    from resetlab.paper.autodesign import BUDGETS, _Objective
    from resetlab.paper.design_space import case7_parameters

    b = BUDGETS["quick"]
    objective = _Objective(load_stage(), b["n_margins"], b["n_resets"],
                           b["n_simulated"])
    rng = np.random.default_rng(3)
    xs = [objective.coordinates(case7_parameters())] + [
        np.array([rng.uniform(lo, hi) for lo, hi in objective.bounds()]) for _ in range(5)]
    serial = [objective.evaluate(x) for x in xs]
    spread = sweep(objective.evaluate, xs, client=client, progress=False)
    key = [(e.reason, e.cost, e.k_p, e.resets_max, e.resets_share) for e in serial]
    assert [(e.reason, e.cost, e.k_p, e.resets_max, e.resets_share) for e in spread] == key
    assert serial[0].feasible  # Case 7 itself: simulated on the workers too


def zdt1(x):
    """ZDT1, the multi-objective search's known-front problem (module level: the workers
    import it)."""
    g = 1.0 + 9.0 * np.mean(x[1:])
    return (float(x[0]), float(g * (1.0 - np.sqrt(x[0] / g)))), 0.0


def test_the_multi_objective_search_is_the_same_on_one_worker_and_on_two(client):
    """NSGA-II (resetlab.paper.pareto.nsga2) run serially and with its generations spread over
    the two worker processes: the same points, objectives and violations, bit for bit; and the
    front search's objective (pickled with its plant, grids and reference errors) evaluates
    Case 7 and random points on the workers to the serial results."""
    from resetlab.paper import load_stage
    from resetlab.paper.pareto import (
        BUDGETS,
        _case7_point,
        _coordinates,
        _FrontObjective,
        nsga2,
        paper_tracking,
    )

    def spread(function, items):
        return sweep(function, items, client=client, progress=False)

    kw = dict(n_objectives=2, pop_size=12, generations=6, seed=4)
    one = nsga2(zdt1, [0.0] * 4, [1.0] * 4, **kw)
    two = nsga2(zdt1, [0.0] * 4, [1.0] * 4, map=spread, **kw)
    for a, b in zip(one[:3], two[:3], strict=True):
        assert np.array_equal(a, b)
    objective = _FrontObjective(load_stage(), BUDGETS["quick"], paper_tracking())
    rng = np.random.default_rng(2)
    x7 = _coordinates(_case7_point(), 0.99)
    xs = [x7] + [x7 + rng.normal(0.0, 0.05, x7.size) for _ in range(3)]
    serial = [objective(x) for x in xs]
    assert [r[:2] for r in spread(objective, xs)] == [r[:2] for r in serial]
    assert serial[0][1] == 0.0  # Case 7 itself is feasible, its objectives computed remotely


@pytest.mark.cluster
@pytest.mark.parametrize("processes", [False, None])
def test_the_same_results_on_a_local_cluster_the_call_starts(processes, plants):
    before = {k: os.environ.get(k) for k in DASK_ENVIRON}
    serial = sweep(simulated, plants[:6], workers=1)
    spread = sweep(simulated_where, plants[:6], workers=2, processes=processes, progress=False)
    assert [s for s, _ in spread] == serial
    if processes is None:  # each worker process runs the kernel on its one thread
        assert {t for _, t in spread} == {"1"}
    # nothing of Dask's worker environment is left in ours
    assert {k: os.environ.get(k) for k in DASK_ENVIRON} == before


def test_monte_carlo_with_item_seeds_equal_on_one_and_two_workers(client):
    seeds = item_seeds(11, 8)
    items = list(zip(monte_carlo_plants(NOMINAL, 8, seed=11), seeds, strict=True))
    one = sweep(noisy_run, items, workers=1)
    assert sweep(noisy_run, items, client=client, chunk=3, progress=False) == one
    assert len(set(one)) == 8  # every item drew its own noise


def test_empty_items_give_an_empty_list_without_a_cluster():
    assert sweep(abs, [], workers=1) == []
    assert sweep(abs, iter(()), scheduler="tcp://127.0.0.1:1") == []  # nothing to connect for


def test_a_generator_of_items_keeps_its_order(client):
    assert sweep(abs, (x - 10 for x in range(20)), client=client, progress=False) == [
        abs(x - 10) for x in range(20)]


# -- errors ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("where", ["serial", "client"])
def test_a_failing_item_names_its_index_and_chains_the_exception(where, client):
    kw = {"workers": 1} if where == "serial" else {"client": client, "chunk": 3,
                                                   "progress": False}
    with pytest.raises(SweepError, match=r"item 7 of the sweep failed: ValueError: no good: 7"
                       ) as info:
        sweep(fails_on_7, range(12), **kw)
    assert info.value.index == 7 and info.value.item == 7
    assert isinstance(info.value.__cause__, ValueError)
    assert str(info.value.__cause__) == "no good: 7"
    again = pickle.loads(pickle.dumps(info.value))  # e.g. a sweep inside a Dask task
    assert (str(again), again.index, again.item) == (str(info.value), 7, 7)


def test_the_client_works_after_a_failed_sweep(client):
    with pytest.raises(SweepError):
        sweep(fails_on_7, range(10), client=client, progress=False)
    assert client.status == "running"
    assert sweep(abs, [-1, -2], client=client, progress=False) == [1, 2]


def test_an_exception_that_cannot_be_pickled_still_names_its_item(client):
    with pytest.raises(SweepError, match=r"item 3 of .*could not be pickled") as info:
        sweep(_raise_unpicklable_on_3, range(6), client=client, chunk=2, progress=False)
    assert info.value.index == 3


class _Unpicklable(Exception):
    def __init__(self):
        super().__init__("holds a generator")
        self.gen = (x for x in ())


def _raise_unpicklable_on_3(x):
    if x == 3:
        raise _Unpicklable()
    return x


@pytest.mark.slow
def test_a_bad_scheduler_address_fails_fast_naming_scheduler():
    t0 = time.perf_counter()
    with pytest.raises(ConnectionError, match=r"scheduler='tcp://127.0.0.1:1'.*within 1 s"):
        sweep(abs, [1], scheduler="tcp://127.0.0.1:1", connect_timeout=1.0)
    # the connect timeout applies (Dask's own default is 30 s); a generous bound for a busy machine
    assert time.perf_counter() - t0 < 15.0
    with pytest.raises(ValueError, match=r"scheduler must be a Dask scheduler address.*http"):
        sweep(abs, [1], scheduler="http://127.0.0.1:8786")


class _Recorder:
    """Replaces distributed.LocalCluster and remembers the clusters made."""

    made: list = []

    def __new__(cls, *args, **kwargs):
        c = LocalCluster(*args, **kwargs)
        cls.made.append(c)
        return c


@pytest.mark.cluster
def test_the_local_cluster_closes_on_error_and_on_ctrl_c(monkeypatch):
    monkeypatch.setattr(distributed, "LocalCluster", _Recorder)
    _Recorder.made.clear()
    with pytest.raises(SweepError):
        sweep(fails_on_7, range(10), workers=2, processes=False, progress=False)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(distributed, "as_completed", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sweep(slow_square, range(10), workers=2, processes=False, progress=False)
    assert len(_Recorder.made) == 2
    assert all(c.status == Status.closed for c in _Recorder.made)


@pytest.mark.parametrize("call, exc, pattern", [
    (lambda: sweep(3, [1]), TypeError, r"function must be callable; got 3"),
    (lambda: sweep(abs, 5), TypeError, r"items must be an iterable .*got 5"),
    (lambda: sweep(abs, "abc"), TypeError, r"items must be an iterable .*got 'abc'"),
    (lambda: sweep(abs, [1], workers=0), ValueError, r"workers must be an integer >= 1; got 0"),
    (lambda: sweep(abs, [1], workers=2.0), ValueError, r"workers must be an integer >= 1"),
    (lambda: sweep(abs, [1], threads_per_worker=0), ValueError, r"threads_per_worker must be"),
    (lambda: sweep(abs, [1], workers=1, threads_per_worker=2), ValueError,
     r"threads_per_worker=2 describes a local cluster, but workers=1 runs serially"),
    (lambda: sweep(abs, [1], workers=1, processes=True), ValueError, r"processes=True describes"),
    (lambda: sweep(abs, [1], processes="yes"), TypeError, r"processes must be True, False or None"),
    (lambda: sweep(abs, [1], progress="yes"), TypeError, r"progress must be True, False or None"),
    (lambda: sweep(abs, [1], workers=1, chunk=0), ValueError, r"chunk must be an integer >= 1"),
    (lambda: sweep(abs, [1], scheduler="tcp://h:1", workers=2), ValueError,
     r"workers describe a local cluster and cannot be given with scheduler"),
    (lambda: sweep(abs, [1], scheduler=8786), TypeError, r"scheduler must be the address .*8786"),
    (lambda: sweep(abs, [1], client="tcp://h:1"), TypeError,
     r"client must be a dask.distributed.Client; got 'tcp://h:1'"),
    (lambda: sweep(abs, [1], client=1, scheduler="tcp://h:1"), ValueError,
     r"give client or scheduler, not both"),
    (lambda: sweep(abs, [1], scheduler="tcp://h:1", connect_timeout=0), ValueError,
     r"connect_timeout must be > 0 \[s\]; got 0.0"),
])
def test_bad_arguments_are_refused_naming_them(call, exc, pattern):
    with pytest.raises(exc, match=pattern):
        call()


# -- progress -------------------------------------------------------------------------------------
def test_progress_shows_dask_s_bar_when_asked_or_on_a_terminal(client, capsys, monkeypatch):
    assert sweep(slow_square, range(8), client=client, progress=True) == [x * x for x in range(8)]
    assert "100% Completed" in capsys.readouterr().out
    sweep(slow_square, range(8), client=client, progress=False)
    assert capsys.readouterr().out == ""
    monkeypatch.setattr(sw, "PROGRESS_AFTER", 0.05)  # automatic: shown once the sweep is long
    sweep(slow_square, range(8), client=client)  # pytest captures stdout: not a terminal
    assert capsys.readouterr().out == ""
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    sweep(slow_square, range(8), client=client)
    assert "100% Completed" in capsys.readouterr().out


# -- seeds and plants -----------------------------------------------------------------------------
def test_item_seeds_are_spawned_children_independent_of_n():
    seeds = item_seeds(42, 5)
    expected = np.random.SeedSequence(42).spawn(5)
    assert [s.spawn_key for s in seeds] == [(i,) for i in range(5)]
    draws = [np.random.default_rng(s).random() for s in seeds]
    assert draws == [np.random.default_rng(s).random() for s in expected]
    assert draws[:3] == [np.random.default_rng(s).random() for s in item_seeds(42, 3)]
    assert item_seeds(42, 0) == []
    for bad in (-1, 1.5, True, None):
        with pytest.raises(ValueError, match="seed must be an integer >= 0"):
            item_seeds(bad, 3)


def test_plant_grid_varies_first_mode_delay_and_gain():
    grid = plant_grid(NOMINAL, first_mode=(0.9, 1.1, 3), delay=(0.8, 1.2, 2), gain=(0.5, 1.5, 2))
    assert len(grid) == 12
    w1 = NOMINAL.modes[0].omega
    # product order: first mode outermost, gain innermost
    factors = [(f, d, g) for f in (0.9, 1.0, 1.1) for d in (0.8, 1.2) for g in (0.5, 1.5)]
    for p, (f, d, g) in zip(grid, factors, strict=True):
        assert p.provenance["variation"] == pytest.approx({"first_mode": f, "delay": d,
                                                           "gain": g}, rel=1e-15)
        # linspace factors times the nominal values: equal to rounding
        np.testing.assert_allclose([p.modes[0].omega, p.delay, p.gain],
                                   [f * w1, d * NOMINAL.delay, g * NOMINAL.gain], rtol=1e-15)
        # the rest of the plant as it was (residues renormalised to 1: equal to rounding)
        assert p.modes[1] == NOMINAL.modes[1] and p.omega_lag == NOMINAL.omega_lag
        assert p.modes[0].zeta == NOMINAL.modes[0].zeta
        np.testing.assert_allclose(p.modes[0].residue, NOMINAL.modes[0].residue, rtol=1e-15)
    assert plant_grid(NOMINAL) == [NOMINAL]
    assert "variation" not in NOMINAL.provenance  # the nominal plant is not touched


def test_monte_carlo_plants_uniform_within_the_half_widths():
    plants = monte_carlo_plants(NOMINAL, 400, seed=5, first_mode=0.1, delay=0.2, gain=0.3)
    f = np.array([[p.provenance["variation"][k] for k in ("first_mode", "delay", "gain")]
                  for p in plants])
    np.testing.assert_allclose(f * [NOMINAL.modes[0].omega, NOMINAL.delay, NOMINAL.gain],
                               [[p.modes[0].omega, p.delay, p.gain] for p in plants], rtol=1e-15)
    half = np.array([0.1, 0.2, 0.3])
    assert np.all(np.abs(f - 1.0) <= half)
    # uniform over the whole range: 400 draws reach within 2 % of each end of it
    assert np.all(f.min(axis=0) < 1 - 0.98 * half) and np.all(f.max(axis=0) > 1 + 0.98 * half)
    # plant i depends on the seed and i only
    assert monte_carlo_plants(NOMINAL, 10, seed=5, first_mode=0.1, delay=0.2,
                              gain=0.3) == plants[:10]
    assert monte_carlo_plants(NOMINAL, 10, seed=6) != monte_carlo_plants(NOMINAL, 10, seed=5)
    # the draws are default_rng(item_seeds(seed, n)[i]).uniform(-1, 1, 3), in this order
    u = np.random.default_rng(item_seeds(5, 1)[0]).uniform(-1.0, 1.0, 3)
    np.testing.assert_allclose(f[0], 1.0 + half * u, rtol=1e-15)
    zero = monte_carlo_plants(NOMINAL, 3, seed=1, first_mode=0.0, delay=0.0, gain=0.0)
    assert zero == [NOMINAL] * 3


def test_plant_helpers_refuse_bad_input():
    with pytest.raises(TypeError, match="plant must be a ModalPlant; got"):
        plant_grid(rl.DelayedPlant(ct.tf([1.0], [1.0, 1.0]), 1e-3))
    with pytest.raises(TypeError, match=r"gain must be a tuple \(low, high, n\)"):
        plant_grid(NOMINAL, gain=[0.8, 1.2, 3])
    with pytest.raises(ValueError, match=r"delay must be \(low, high, n\) with 0 < low <= high"):
        plant_grid(NOMINAL, delay=(1.2, 0.8, 3))
    with pytest.raises(ValueError, match=r"low == high when n == 1"):
        plant_grid(NOMINAL, delay=(0.8, 1.2, 1))
    with pytest.raises(ValueError, match="first_mode up to a factor 4.5 moves the first mode"):
        plant_grid(NOMINAL, first_mode=(1.0, 4.5, 2))
    with pytest.raises(ValueError, match=r"gain must be a relative half-width in \[0, 1\)"):
        monte_carlo_plants(NOMINAL, 3, seed=1, gain=1.0)
    with pytest.raises(ValueError, match="n must be an integer >= 0; got -1"):
        monte_carlo_plants(NOMINAL, -1, seed=1)
    rigid = rl.ModalPlant(1.0, 0.0, 1e4, (rl.Mode(0.0, 0.0, 1.0),))
    with pytest.raises(ValueError, match="plant must have a flexible mode"):
        monte_carlo_plants(rigid, 2, seed=1)


@pytest.mark.cluster
def test_executor_shares_one_cluster_between_sweeps():
    from resetlab.sweep import executor

    items = list(range(12))
    with executor(workers=2, threads_per_worker=1, processes=False) as run:
        first, second = run(_square, items), run(_square, items[::-1])
    assert first == [_square(i) for i in items] and second == first[::-1]
    with executor(workers=1) as run:  # serial: no Dask
        assert run(_square, items) == first


def _square(x):
    return x * x
