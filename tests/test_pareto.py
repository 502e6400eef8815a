"""resetlab.paper.pareto: NSGA-II finds known fronts and does not depend on the map, the
committed fronts are non-dominated and rebuild their points, Case 9 holds its bounds and its
file is its loop, and bad input is refused."""

import json
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from resetlab.paper import load_stage
from resetlab.paper.design_space import build_loop
from resetlab.paper.designs import load_designs
from resetlab.paper.pareto import (
    GM_WORST_MIN_DB,
    OBJECTIVES,
    TRACKING_HZ,
    Front,
    FrontPoint,
    Objectives,
    design_front,
    non_dominated,
    nsga2,
    objectives,
    pick_case9,
)
from resetlab.paper.results import find_root
from resetlab.units import hz_to_rad
from resetlab.warnings import SamplingWarning
from test_autodesign import ABOVE_NYQUIST, AVX2_HINT

DESIGNS = find_root() / "designs"
FOLDERS = {"full": DESIGNS, "quick": DESIGNS / "quick"}
SENSE = np.array([1.0, -1.0, -1.0, -1.0])  # tracking minimised, the others maximised


def zdt1(x):
    """ZDT1: two objectives, front ``f2 = 1 - sqrt(f1)`` where ``x[1:] = 0``."""
    g = 1.0 + 9.0 * np.mean(x[1:])
    return (float(x[0]), float(g * (1.0 - np.sqrt(x[0] / g)))), 0.0


def zdt1_constrained(x):
    """ZDT1 with ``f1 >= 0.4`` (violation ``0.4 - f1``): the front is cut at 0.4."""
    f, _ = zdt1(x)
    return f, max(0.0, 0.4 - f[0])


def _front(F, V):
    ok = np.flatnonzero(V == 0)
    return F[ok[non_dominated(F[ok])]]


# -- the optimiser on problems with known fronts ------------------------------------------------
@pytest.mark.slow
def test_nsga2_finds_the_analytic_front_of_zdt1():
    """The non-dominated points of every evaluation lie on f2 = 1 - sqrt(f1) (to 0.02 at
    worst, 0.005 on average) and span it: f1 from below 0.02 to above 0.95."""
    X, F, V, results = nsga2(zdt1, [0.0] * 5, [1.0] * 5, n_objectives=2, pop_size=40,
                             generations=120, seed=3)
    assert X.shape == (4800, 5) and F.shape == (4800, 2) and len(results) == 4800
    front = _front(F, V)
    gap = front[:, 1] - (1.0 - np.sqrt(front[:, 0]))
    assert np.all(gap >= -1e-12)  # nothing beyond the analytic front
    assert gap.max() < 0.02 and gap.mean() < 0.005
    assert front[:, 0].min() < 0.02 and front[:, 0].max() > 0.95
    assert len(front) >= 30


@pytest.mark.slow
def test_nsga2_keeps_to_the_constraint():
    """Infeasible points are dominated by feasible ones (Deb's rule): the front starts at
    f1 = 0.4 and follows the analytic curve beyond it."""
    X, F, V, _ = nsga2(zdt1_constrained, [0.0] * 5, [1.0] * 5, n_objectives=2, pop_size=40,
                       generations=100, seed=1)
    front = _front(F, V)
    assert front[:, 0].min() >= 0.4 and front[:, 0].min() < 0.42
    assert np.max(front[:, 1] - (1.0 - np.sqrt(front[:, 0]))) < 0.02
    assert np.any(V > 0) and np.all(V[V > 0] == np.maximum(0.0, 0.4 - F[V > 0, 0]))


@pytest.mark.slow
def test_nsga2_does_not_depend_on_the_map_and_is_seeded():
    """A thread pool gives the builtin map's run exactly; another seed another run; the
    given first point is evaluated first."""
    def pool_map(function, items):
        with ThreadPoolExecutor(2) as pool:
            return list(pool.map(function, list(items)))

    kw = dict(n_objectives=2, pop_size=12, generations=8, initial=[[0.5, 0.0, 0.0]])
    a = nsga2(zdt1, [0.0] * 3, [1.0] * 3, seed=7, **kw)
    b = nsga2(zdt1, [0.0] * 3, [1.0] * 3, seed=7, map=pool_map, **kw)
    c = nsga2(zdt1, [0.0] * 3, [1.0] * 3, seed=8, **kw)
    for u, v in zip(a[:3], b[:3], strict=True):
        assert np.array_equal(u, v)
    assert not np.array_equal(a[0], c[0])
    assert np.array_equal(a[0][0], [0.5, 0.0, 0.0])


def test_non_dominated_against_a_brute_force_check():
    rng = np.random.default_rng(5)
    F = rng.random((200, 3))
    picked = set(non_dominated(F).tolist())
    for i, f in enumerate(F):
        dominated = np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1))
        assert (i in picked) == (not dominated), i


@pytest.mark.parametrize("kwargs, match", [
    (dict(lower=[0.0, 1.0], upper=[1.0, 1.0]), "lower < upper"),
    (dict(lower=[0.0], upper=[1.0, 1.0]), "of one length"),
    (dict(pop_size=3), "pop_size must be"),
    (dict(generations=0), "generations must be"),
    (dict(n_objectives=3), "must return 3 objectives per point"),
    (dict(initial=[[2.0, 0.0]]), "initial: every point must lie in the box"),
    (dict(initial=[[0.5, 0.5]] * 9), "initial holds 9 points; at most pop_size = 8"),
])
def test_nsga2_refuses_bad_input_naming_it(kwargs, match):
    args = dict(lower=[0.0, 0.0], upper=[1.0, 1.0], n_objectives=2, pop_size=8, generations=2)
    args.update(kwargs)
    lower, upper = args.pop("lower"), args.pop("upper")
    with pytest.raises(ValueError, match=match):
        nsga2(zdt1, lower, upper, **args)


@pytest.mark.parametrize("result, match", [
    (((np.nan, 1.0), 0.0), "finite objectives"),
    (((0.0, 1.0), -1.0), "finite violation >= 0"),
    (((0.0, 1.0), np.inf), "finite violation >= 0"),
])
def test_nsga2_refuses_a_bad_evaluation(result, match):
    with pytest.raises(ValueError, match=match):
        nsga2(lambda x: result, [0.0], [1.0], n_objectives=2, pop_size=4, generations=1)


def test_design_front_and_pick_case9_refuse_bad_arguments():
    with pytest.raises(ValueError, match=r"budget must be one of \['full', 'quick'\]"):
        design_front(budget="huge")
    with pytest.raises(ValueError, match="seed must be an int >= 0; got -1"):
        design_front(seed=-1)
    with pytest.raises(TypeError, match="front must be a Front"):
        pick_case9({"points": []})
    with pytest.raises(TypeError, match="loop must be a ResetLoop"):
        objectives("Case 7")


# -- the committed fronts --------------------------------------------------------------------------
@pytest.mark.parametrize("budget", sorted(FOLDERS))
def test_the_committed_front_is_non_dominated_and_case9_within_its_bounds(budget):
    d = load_designs(FOLDERS[budget])
    front = d.front
    assert (front["budget"], front["objectives"]) == (budget, list(OBJECTIVES))
    assert front["tracking_hz"] == list(TRACKING_HZ)
    F = np.array([[p[n] for n in OBJECTIVES] for p in front["points"]]) * SENSE
    assert np.array_equal(non_dominated(F), np.arange(len(F)))  # none dominates another
    assert front["feasible"] + sum(front["rejected"].values()) == front["evaluations"]
    assert np.all(np.diff(F[:, 0]) >= 0)  # by increasing tracking ratio
    if budget == "full":
        assert len(F) >= 30
    c9 = front["case9"]
    assert c9["bound_gm_db"] == max(GM_WORST_MIN_DB, c9["bound_gm_db"])
    assert c9["bound_pm_deg"] is None  # Case 7's worst PM is reported, not held
    eligible = [i for i, p in enumerate(front["points"]) if p["worst_gm_db"] >= c9["bound_gm_db"]]
    assert c9["eligible"] == len(eligible)
    if c9["index"] is None:
        assert d.case9 is None and not any(t.startswith("confirmed") for t in c9["tried"])
        return
    assert c9["index"] in eligible and c9["tried"][-1].startswith("confirmed")
    assert eligible.index(c9["index"]) == len(c9["tried"]) - 1  # the first that passed
    m = c9["measured"]
    assert m["pm_deg"] >= 60.0 and m["gm_db"] >= 6.0 and m["s_peak_db"] <= 6.0
    assert m["resets_max"] == 2.0
    design, origin = c9["design"], front["points"][c9["index"]]
    assert design["parameters"] == origin["parameters"]
    assert 0.5 * origin["k_p"] <= design["k_p"] <= origin["k_p"]  # lowered, if at all
    assert design["worst_gm_db"] >= c9["bound_gm_db"] and design["n_unstable"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("budget", sorted(FOLDERS))
def test_case9_file_is_its_design_and_its_objectives_rebuild(budget):
    """Case 9's controller file loads to the loop of its recorded design, bit for bit, and the
    design's recorded objectives are that loop's, recomputed."""
    d = load_designs(FOLDERS[budget])
    c9 = d.front["case9"]
    if c9["index"] is None:
        pytest.skip(f"the {budget} search confirmed no Case 9 (front.json says why)")
    point = c9["design"]
    stage = load_stage()
    a = d.case9.loop(stage)
    b = build_loop(point["parameters"], point["k_p"], stage)
    w = hz_to_rad(np.geomspace(10.0, 5000.0, 300))
    assert np.array_equal(a.open_loop(w, 1), b.open_loop(w, 1))
    o = objectives(a, grid_points=d.front["grid_points"])
    np.testing.assert_allclose(o.vector(), [point[n] for n in OBJECTIVES], rtol=1e-9)
    np.testing.assert_allclose(o.rms_um, point["rms_um"], rtol=1e-9)
    assert o.n_unstable == point["n_unstable"] == 0


def test_front_record_round_trips_through_json():
    d = load_designs(FOLDERS["quick"])
    text = json.dumps(d.front, indent=2, allow_nan=False) + "\n"
    assert text == (FOLDERS["quick"] / "front.json").read_text()


def _front_of(record: dict) -> Front:
    """A Front rebuilt from a front.json record."""
    points = tuple(FrontPoint(p["parameters"], p["gain_ratio"], p["k_p"], Objectives(
        p["tracking_ratio"], p["worst_gm_db"], p["worst_pm_deg"], p["omega_b_hz"],
        tuple(p["rms_um"]), p["case1_ratio"], p["n_unstable"], record["grid_points"] ** 3))
        for p in record["points"])
    return Front(record["budget"], record["seed"], points, record["evaluations"],
                 record["feasible"], record["rejected"], record["grid_points"])


@pytest.mark.slow
def test_pick_case9_picks_the_committed_case9_from_the_committed_front():
    """Case 7's worst GM over the search's grid (and 5 dB) is the bound; the first eligible
    design by tracking ratio that the virtual experiment confirms (its gain lowered where the
    measured margins ask for it) is the committed Case 9, measured as front.json records."""
    d = load_designs(FOLDERS["full"])
    pick = d.front["case9"]
    c9 = pick_case9(_front_of(d.front), n_confirm=len(pick["tried"]))
    assert (c9.bound_gm_db, c9.bound_pm_deg) == (pick["bound_gm_db"], pick["bound_pm_deg"])
    assert (c9.eligible, list(c9.tried), c9.index) == (pick["eligible"], pick["tried"],
                                                        pick["index"])
    if pick["index"] is None:
        assert c9.point is None
        return
    assert c9.point.to_dict() == pick["design"], AVX2_HINT
    assert c9.simulation.pm_deg == pick["measured"]["pm_deg"]
    assert c9.simulation.gm_db == pick["measured"]["gm_db"]
    assert c9.controller() == d.case9


def test_the_front_search_evaluates_a_block_above_nyquist_without_a_warning():
    """A point whose shaping filter has a zero above the Nyquist frequency goes through the
    front's objective (tracking run and plant grid included) without a SamplingWarning, as in
    the Case 8 search."""
    from resetlab.paper.cases import paper_spec
    from resetlab.paper.pareto import BUDGETS, _coordinates, _FrontObjective, paper_tracking

    objective = _FrontObjective(load_stage(), BUDGETS["quick"], paper_tracking())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        p = ABOVE_NYQUIST | {"f_i_hz": paper_spec(7).tracking.f_i_hz}  # Case 7's corner
        _, violation, point = objective(_coordinates(p, 0.9))
    assert violation == 0.0 and isinstance(point, FrontPoint)
    assert not [w for w in caught if issubclass(w.category, SamplingWarning)]
