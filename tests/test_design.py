"""resetlab.design: the shaping-filter design checked by routes it does not use (numpy.polynomial
for the constraints, python-control's own evaluation of the filter and scipy's minimize_scalar
for its phase peak), and the general tuning against closed forms, python-control's
stability_margins and a brute-force search."""

import control as ct
import numpy as np
import pytest
from numpy.polynomial import polynomial as npp
from scipy.optimize import brentq, minimize_scalar

import resetlab as rl
from resetlab import design
from resetlab.cglp import cglp_omega_r
from resetlab.design import (
    design_shaping_max_phase,
    shaping_constraints,
    tune_loop,
)
from resetlab.loop import DualLoop
from resetlab.margins import loop_margins

# the toolbox's example: a CgLp with omega_l = 2 pi 50 rad/s and gamma = 0, peak at 100 Hz
W_R = cglp_omega_r(2 * np.pi * 50.0, 0.0)  # = 2 pi 50 / sqrt(1 + (4/pi)^2) = 194.05 rad/s
W_PK = 2 * np.pi * 100.0
K_INF = 0.3
PHI_MAX = np.deg2rad(15.0)


# -- independent checks of a shaping filter ---------------------------------------------------
def _eq_by_numpy(a, b):
    """c_{2m-2} + c_{2m-1} of A(x)B(-x) by numpy.polynomial, and the size of the terms."""
    c = npp.polymul(a, npp.polymul(b, [1.0]) * (-1.0) ** np.arange(len(b)))
    terms = npp.polymul(np.abs(a), np.abs(b))
    p = len(a) - 1
    return (np.array([c[2 * m - 2] + c[2 * m - 1] for m in range(1, p + 1)]),
            np.array([terms[2 * m - 2] + terms[2 * m - 1] for m in range(1, p + 1)]))


def _phase(filt, w):
    return np.angle(filt(1j * np.atleast_1d(w)))


def _peak(filt, w_pk):
    """The phase maximum of python-control's response within +-0.6 decades of w_pk, by
    minimize_scalar (in log omega) started from a dense scan's best sample."""
    x = np.linspace(np.log(w_pk) - 0.6 * np.log(10), np.log(w_pk) + 0.6 * np.log(10), 2001)
    ph = _phase(filt, np.exp(x))
    i = int(np.argmax(ph))
    lo, hi = x[max(i - 1, 0)], x[min(i + 1, x.size - 1)]
    res = minimize_scalar(lambda t: -_phase(filt, np.exp(t))[0], bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-10})
    return float(np.exp(res.x)), float(-res.fun)


def _check_design(d, order, phase_max):
    """Everything the design promises, checked without resetlab.design."""
    a, b = d.a, d.b
    assert a.shape == b.shape == (order + 1,) and a[0] == 1.0 and b[0] == 1.0
    eq, size = _eq_by_numpy(a, b)
    # SLSQP holds the equalities to rounding: 1e-9 of the terms they add is ample
    assert np.all(np.abs(eq) <= 1e-9 * size), eq / size
    # k_inf from the coefficients and from the filter far above every corner
    assert a[-1] / b[-1] == pytest.approx(K_INF, rel=1e-9)
    assert d.k_inf_achieved == pytest.approx(K_INF, rel=1e-9)
    assert abs(d.filter(1j * W_R * 1e7)) == pytest.approx(K_INF, rel=1e-5)  # corners ~ W_R
    assert abs(d.filter(0.0)) == pytest.approx(1.0, rel=1e-12)  # a_0 = b_0 = 1
    # stable and minimum-phase
    assert np.all(d.filter.poles().real < 0) and np.all(d.filter.zeros().real < 0)
    # the phase peaks at omega_peak (to 1e-3 relative) with the value reported, <= phase_max
    w_at, ph_at = _peak(d.filter, W_PK)
    assert w_at == pytest.approx(W_PK, rel=1e-3)
    assert ph_at <= phase_max + 1e-9
    assert float(_phase(d.filter, W_PK)[0]) == pytest.approx(d.phase_at_peak, abs=1e-10)


@pytest.fixture(scope="module")
def toolbox_designs():
    return {p: design_shaping_max_phase(K_INF, W_R, p, W_PK, PHI_MAX) for p in (3, 4)}


@pytest.mark.slow
@pytest.mark.parametrize("order", [3, 4])
def test_toolbox_example_orders_3_and_4(toolbox_designs, order):
    """Orders 3 and 4 meet every constraint and reach the 15 deg bound (seen 15.000000 deg)."""
    d = toolbox_designs[order]
    assert d.feasible and d.constraint_residual < 1e-6
    _check_design(d, order, PHI_MAX)
    # the bound is active: the peak is the bound, to SLSQP's 1e-12 tolerance
    assert d.phase_at_peak == pytest.approx(PHI_MAX, abs=1e-9)
    assert d.omega_r == W_R and d.omega_peak == pytest.approx(W_PK, rel=1e-14)


def test_constraints_are_a_first_order_lag_identity(toolbox_designs):
    """The docstring's reading of Eq_m: A(x)B(-x) - c_2p x^2p = (1 - x) Q(x^2) exactly."""
    for d in toolbox_designs.values():
        p = len(d.a) - 1
        c = npp.polymul(d.a, d.b * (-1.0) ** np.arange(p + 1))
        assert c[-1] == pytest.approx((-1) ** p * d.a[-1] * d.b[-1], rel=1e-14)
        q, rem = npp.polydiv(c[:-1], [1.0, -1.0])  # divide by (1 - x)
        scale = np.abs(c).max()
        assert np.all(np.abs(rem) <= 1e-9 * scale)
        assert np.all(np.abs(q[1::2]) <= 1e-9 * scale)  # Q has even powers only


def _order2_peaks(k_inf, a1_grid):
    """Peak frequencies [omega_r] of every order-2 shaping filter: the constraints leave a_1 free
    (b_1 = a_1 + 1, b_2 = a_1 (a_1 + 1)/(1 + a_1 (1 - k_inf)), a_2 = k_inf b_2), evaluated with
    python-control on a dense grid."""
    v = np.geomspace(0.1, 1000.0, 20001)
    peaks = []
    for a1 in a1_grid:
        b2 = a1 * (a1 + 1) / (1 + a1 * (1 - k_inf))
        a = [1.0, a1, k_inf * b2]
        b = [1.0, a1 + 1.0, b2]
        eq, size = _eq_by_numpy(a, b)
        assert np.all(np.abs(eq) <= 1e-12 * size)  # the family does meet Eq_1, Eq_2
        ph = np.unwrap(np.angle(ct.tf(a[::-1], b[::-1])(1j * v)))
        k = np.flatnonzero((ph[1:-1] > ph[:-2]) & (ph[1:-1] >= ph[2:])) + 1
        peaks += list(v[k])
    return np.array(peaks)


@pytest.mark.slow
def test_toolbox_example_order_2_is_infeasible():
    """Order 2 cannot put its phase peak at 100 Hz (3.24 omega_r): every order-2 shaping filter
    with k_inf = 0.3 peaks at 9.35 omega_r or above (289 Hz); so the design reports infeasible,
    with the nearest shaping filter (Eq_m and k_inf met) and the slope residual saying why."""
    peaks = _order2_peaks(K_INF, np.geomspace(1e-3, 1e3, 3001))
    assert peaks.min() > 9.3 and W_PK / W_R < 3.3  # seen 9.349
    d = design_shaping_max_phase(K_INF, W_R, 2, W_PK, PHI_MAX, starts=8)
    assert not d.feasible and d.constraint_residual > 0.1  # seen 0.28
    assert d.constraint_residual == max(d.residuals.values())
    eq, size = _eq_by_numpy(d.a, d.b)
    assert np.all(np.abs(eq) <= 1e-9 * size)
    assert d.k_inf_achieved == pytest.approx(K_INF, rel=1e-9)
    assert d.residuals["slope"] > 0.1
    assert np.all(d.filter.poles().real < 0) and np.all(d.filter.zeros().real < 0)


@pytest.mark.slow
def test_phase_max_out_of_reach_gives_the_highest_peak_below_it():
    """Asking 80 deg of order 3: feasible, peak 69.92 deg < 80 deg, held there by the damping
    floor (the zeros just below the peak sit at zeta_min); with zeta_min = 0.02 the 80 deg is
    reached."""
    phi = np.deg2rad(80.0)
    d = design_shaping_max_phase(K_INF, W_R, 3, W_PK, phi, starts=10)
    assert d.feasible
    _check_design(d, 3, phi)
    assert np.rad2deg(d.phase_at_peak) == pytest.approx(69.918, abs=1e-3)
    z = d.filter.zeros()
    pair = z[np.abs(z.imag) > 0]
    assert -pair.real / np.abs(pair) == pytest.approx([0.05, 0.05], rel=1e-6)
    sharper = design_shaping_max_phase(K_INF, W_R, 3, W_PK, phi, starts=10, zeta_min=0.02)
    assert sharper.feasible and sharper.phase_at_peak == pytest.approx(phi, abs=1e-9)


@pytest.mark.slow
def test_same_seed_same_design():
    d1, d2 = (design_shaping_max_phase(K_INF, W_R, 3, W_PK, PHI_MAX, starts=4, seed=7)
              for _ in range(2))
    assert d1.a.tobytes() == d2.a.tobytes() and d1.b.tobytes() == d2.b.tobytes()
    with pytest.raises(ValueError):
        d1.a[0] = 2.0  # read-only


def test_shaping_constraints_against_numpy():
    rng = np.random.default_rng(3)
    a, b = np.r_[1.0, rng.uniform(0.1, 2.0, 3)], np.r_[1.0, rng.uniform(0.1, 2.0, 3)]
    eq, size = _eq_by_numpy(a, b)
    # the same sums by two routes: rounding only
    np.testing.assert_allclose(shaping_constraints(a, b), eq / size, rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="a and b"):
        shaping_constraints([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="a and b"):
        shaping_constraints([1.0, np.nan], [1.0, 2.0])


def test_nothing_converged_raises(monkeypatch):
    monkeypatch.setattr(design, "_solve", lambda problem, theta: None)
    monkeypatch.setattr(design, "_nearest", lambda problem, theta: (theta, False))
    with pytest.raises(RuntimeError, match="none of the 2 local searches converged"):
        design_shaping_max_phase(K_INF, W_R, 3, W_PK, PHI_MAX, starts=2)


GOOD = dict(k_inf=K_INF, omega_r=W_R, order=3, omega_peak=W_PK, phase_max=PHI_MAX)


@pytest.mark.parametrize("name, value, error", [
    ("order", 1, ValueError), ("order", 9, ValueError), ("order", 2.5, ValueError),
    ("order", True, ValueError),
    ("k_inf", 0.0, ValueError), ("k_inf", -0.3, ValueError), ("k_inf", np.nan, ValueError),
    ("k_inf", np.inf, ValueError), ("k_inf", "0.3", TypeError),
    ("omega_r", 0.0, ValueError), ("omega_r", -1.0, ValueError), ("omega_r", np.nan, ValueError),
    ("omega_peak", 0.0, ValueError), ("omega_peak", -W_PK, ValueError),
    ("omega_peak", np.inf, ValueError),
    ("phase_max", np.nan, ValueError), ("phase_max", 4.0, ValueError),
    ("starts", 0, ValueError), ("seed", -1, ValueError), ("zeta_min", 0.0, ValueError),
    ("zeta_min", 2.0, ValueError),
])
def test_design_bad_input(name, value, error):
    kw = dict(GOOD, **{name: value})
    with pytest.raises(error, match=name) as info:
        design_shaping_max_phase(kw.pop("k_inf"), kw.pop("omega_r"), kw.pop("order"),
                                 kw.pop("omega_peak"), kw.pop("phase_max"), **kw)
    if error is ValueError and name != "order":  # the message shows the value
        assert repr(float(value)) in str(info.value) or str(value) in str(info.value)


# -- tune_loop ---------------------------------------------------------------------------------
class _Loop:
    """The smallest loop tune_loop accepts: gain * L for a python-control L."""

    def __init__(self, L):
        self.L = L

    def open_loop(self, omega, n=1):
        return self.L(1j * np.asarray(omega, dtype=float))

    def margins(self, omega):
        return loop_margins(omega, self.open_loop)

    def check_stable(self):
        if np.any(ct.feedback(self.L, 1).poles().real >= 0):
            raise ValueError("unstable")


P3 = ct.tf([1.0], [1.0, 1.0, 0.0])  # 1/(s(s+1))
W = np.geomspace(1e-2, 1e2, 4000)


def test_pm_bound_gives_sqrt2():
    """1/(s(s+1)) with PM >= 45 deg: gain sqrt(2), crossover 1 rad/s, python-control agrees."""
    t = tune_loop(lambda gain: _Loop(gain * P3), W, pm_min=np.deg2rad(45.0), gm_min=1.0)
    # the gain is found on the sampled loop (PM interpolated in log omega on 4000 points: ~1e-6)
    assert t.gain == pytest.approx(np.sqrt(2.0), rel=1e-5)
    assert t.margins.omega_b == pytest.approx(1.0, rel=1e-5)
    _, pm, _, _, wgc, _ = ct.stability_margins(t.gain * P3)
    assert wgc == pytest.approx(t.margins.omega_b, rel=1e-9)  # two root-finders, one function
    assert pm == pytest.approx(np.rad2deg(t.margins.phase_margin), abs=1e-7)
    assert pm == pytest.approx(45.0, abs=1e-3)
    assert t.parameters == {} and t.iterations == 0


def test_gm_bound_with_refinement_on_a_dual_loop():
    """1/(s(s+1)(s+2)) has GM 6 (phase crossover sqrt(2) rad/s): GM >= 2 gives gain 3; the
    refined GM (GM scales as 1/gain) keeps it at the bound from the safe side."""
    G = ct.tf([1.0], [1.0, 3.0, 2.0, 0.0])
    t = tune_loop(lambda gain: DualLoop(G, None, ct.tf([gain], [1.0])), W, pm_min=0.0,
                  gm_min=2.0)
    assert t.gain <= 3.0 * (1 + 1e-12) and t.gain == pytest.approx(3.0, rel=1e-6)
    gm, _, _, wpc, _, _ = ct.stability_margins(t.gain * G)
    assert gm == pytest.approx(t.margins.gain_margin, rel=1e-9)
    assert t.margins.gain_margin >= 2.0 * (1 - 1e-12)
    assert wpc == pytest.approx(np.sqrt(2.0), rel=1e-9)
    assert isinstance(t.loop, DualLoop)


# a lead (1 + s/z)/(1 + s/(10 z)) on 1/(s(s+1)(s/10+1)): the lead corner z is the parameter
PLANT = ct.tf([1.0], [0.1, 1.1, 1.0, 0.0])
PM45, GM2 = np.deg2rad(45.0), 2.0


def _lead_loop(gain, z):
    return gain * ct.tf([1.0 / z, 1.0], [0.1 / z, 1.0]) * PLANT


def _best_gain_by_stability_margins(z):
    """Largest gain with PM >= 45 deg and GM >= 2 by bisection on python-control's margins
    (PM falls and GM = GM_1/gain falls with the gain here, so the admissible gains are an
    interval from 0), and its crossover."""
    def ok(g):
        gm, pm, _, _, _, _ = ct.stability_margins(_lead_loop(g, z))
        return pm >= 45.0 and gm >= GM2

    lo, hi = 1e-2, 1e3
    assert ok(lo) and not ok(hi)
    while hi / lo > 1 + 1e-9:
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    L = _lead_loop(lo, z)
    wc = brentq(lambda w: abs(L(1j * w)) - 1.0, 1e-3, 1e3, xtol=1e-14)
    return lo, wc


@pytest.mark.slow
def test_one_parameter_against_brute_force():
    """tune_loop's lead corner and crossover against a brute-force grid of z (40 points over
    three decades, then 41 within +-10 % of the best), each tuned by bisection on
    stability_margins."""
    t = tune_loop(lambda gain, z: _Loop(_lead_loop(gain, z)), W,
                  parameters={"z": (1.0, 0.1, 100.0)}, pm_min=PM45, gm_min=GM2)
    coarse = np.geomspace(0.1, 100.0, 40)
    wc = [_best_gain_by_stability_margins(z)[1] for z in coarse]
    z0 = coarse[int(np.argmax(wc))]
    fine = np.geomspace(z0 / 1.1, z0 * 1.1, 41)
    wc = np.array([_best_gain_by_stability_margins(z)[1] for z in fine])
    z_best, wc_best = fine[int(np.argmax(wc))], wc.max()
    # the grid's interpolated PM is within ~1e-6 rad of the refined one on 4000 points, and the
    # optimum is flat in z: the crossovers agree to 1e-4, the corners to the fine grid's steps
    assert t.margins.omega_b == pytest.approx(wc_best, rel=1e-4)
    assert t.parameters["z"] == pytest.approx(z_best, rel=0.02)
    assert 0.1 <= t.parameters["z"] <= 100.0 and t.iterations > 0
    gm, pm, _, _, wgc, _ = ct.stability_margins(_lead_loop(t.gain, t.parameters["z"]))
    assert pm >= 45.0 - 1e-3 and gm >= GM2 * (1 - 1e-9)
    assert wgc == pytest.approx(t.margins.omega_b, rel=1e-9)


@pytest.mark.slow
def test_unit_open_loop_replaces_building_in_the_search():
    """With unit_open_loop the search builds no loop: build is called twice (refined GM and the
    result), and the answer is the same as building each time."""
    calls = []

    def build(gain, z):
        calls.append((gain, z))
        return _Loop(_lead_loop(gain, z))

    fast = tune_loop(build, W, parameters={"z": (1.0, 0.1, 100.0)}, pm_min=PM45, gm_min=GM2,
                     unit_open_loop=lambda z: _lead_loop(1.0, z)(1j * W))
    assert len(calls) == 2
    calls.clear()
    slow = tune_loop(build, W, parameters={"z": (1.0, 0.1, 100.0)}, pm_min=PM45, gm_min=GM2)
    assert len(calls) > 10
    assert fast.gain == slow.gain and fast.parameters == slow.parameters  # same arrays


def test_no_admissible_gain_names_the_bounds():
    with pytest.raises(ValueError, match=r"no gain meets PM >= 179 deg .* GM >= 0 dB"):
        tune_loop(lambda gain: _Loop(gain * P3), W, pm_min=np.deg2rad(179.0), gm_min=1.0)


def test_gain_beyond_the_scan_is_refused():
    with pytest.raises(ValueError, match="end of the scan"):
        tune_loop(lambda gain: _Loop(1e-3 * gain * P3), W, pm_min=PM45, gm_min=1.0)


def test_a_failing_build_propagates_with_context():
    def build(gain, z):
        raise ZeroDivisionError("no loop here")

    with pytest.raises(ZeroDivisionError, match="no loop here") as info:
        tune_loop(build, W, parameters={"z": (1.0, 0.1, 10.0)}, pm_min=PM45, gm_min=1.0)
    assert any("build(gain=1.0, **{'z': 1.0})" in n for n in info.value.__notes__)
    with pytest.raises(TypeError, match="build must return a loop"):
        tune_loop(lambda gain: object(), W, pm_min=PM45, gm_min=1.0)


def _tune(**kw):
    args = dict(build=lambda gain, z=1.0: _Loop(gain * P3), omega=W, pm_min=PM45, gm_min=1.0)
    args.update(kw)
    return tune_loop(args.pop("build"), args.pop("omega"), **args)


@pytest.mark.parametrize("kw, error, match", [
    ({"pm_min": -0.1}, ValueError, "pm_min"), ({"pm_min": np.pi}, ValueError, "pm_min"),
    ({"pm_min": np.nan}, ValueError, "pm_min"), ({"gm_min": 0.5}, ValueError, "gm_min"),
    ({"gm_min": np.inf}, ValueError, "gm_min"), ({"gm_min": "2"}, TypeError, "gm_min"),
    ({"parameters": {"z": (1.0, 2.0, 3.0)}}, ValueError, r"parameters\['z'\].*low <= start"),
    ({"parameters": {"z": (1.0, 0.0, 3.0)}}, ValueError, r"parameters\['z'\].*0 < low"),
    ({"parameters": {"z": (1.0, 3.0, 2.0)}}, ValueError, r"parameters\['z'\]"),
    ({"parameters": {"z": (1.0, 0.5)}}, ValueError, r"parameters\['z'\].*three"),
    ({"parameters": {"z": (np.nan, 0.5, 2.0)}}, ValueError, r"parameters\['z'\]"),
    ({"parameters": {"gain": (1.0, 0.5, 2.0)}}, ValueError, "other than 'gain'"),
    ({"parameters": [("z", (1.0, 0.5, 2.0))]}, TypeError, "parameters must be a dict"),
    ({"maxiter": 0}, ValueError, "maxiter"), ({"xatol": 0.0}, ValueError, "xatol"),
    ({"fatol": -1.0}, ValueError, "fatol"), ({"build": 3}, TypeError, "build"),
    ({"unit_open_loop": 3}, TypeError, "unit_open_loop"),
    ({"omega": [1.0, -1.0]}, ValueError, "omega"),
])
def test_tune_loop_bad_input(kw, error, match):
    with pytest.raises(error, match=match):
        _tune(**kw)


@pytest.mark.slow
def test_reset_loop_with_a_cglp():
    """tune_loop on a ResetLoop with a CgLp, the gain in C_pos: L_1 scales exactly with the gain
    (the reset element is homogeneous), the gain agrees with a bisection on ResetLoop.margins
    (refined margins), and the CgLp's lead buys crossover over the linear loop."""
    cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    G = ct.tf([1e4], [1e-3, 1.0, 0.0]) * ct.tf([1.0], [1.0 / 3000.0, 1.0])
    w = np.geomspace(1.0, 1e5, 2000)

    def build(gain, reset=cg):
        return rl.ResetLoop(G, reset, c_pos=gain * rl.pi_controller(1.0, 20.0),
                            check_stability=False)

    t = tune_loop(build, w, pm_min=PM45, gm_min=GM2)
    # homogeneity: one product of the same blocks, rounding only
    np.testing.assert_allclose(t.loop.open_loop(w, 1), t.gain * build(1.0).open_loop(w, 1),
                               rtol=1e-12)

    def admissible(g):
        m = build(g).margins(w)
        return m.phase_margin >= PM45 and m.gain_margin >= GM2

    lo, hi = t.gain / 2, t.gain * 2
    assert admissible(lo) and not admissible(hi)
    while hi / lo > 1 + 1e-10:
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if admissible(mid) else (lo, mid)
    # the search's PM is interpolated on 400 points a decade: its gain is within 1e-5 of the
    # refined bound (seen 1.3e-6), and the PM within 1e-4 deg of 45 (seen 4.5e-5)
    assert t.gain == pytest.approx(lo, rel=1e-5)
    assert np.rad2deg(t.margins.phase_margin) == pytest.approx(45.0, abs=1e-4)
    linear = tune_loop(lambda gain: build(gain, reset=None), w, pm_min=PM45, gm_min=GM2)
    assert t.margins.omega_b > 1.3 * linear.margins.omega_b  # seen 828 vs 614 rad/s
