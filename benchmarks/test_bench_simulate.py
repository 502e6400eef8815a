"""Closed-loop steps per second: the kernel against a hand-written C step, the previous
kernel, a plain numpy loop and python-control's nlsys; and the cost of a call.

All run the same discrete Case 7 loop (the same ``ClosedLoopMatrices`` and reset map) on
the same 50 Hz sine and are checked against each other; the module prints steps/s and the
ratios. The C step (``c_reference.py``) is compiled with the system's ``cc`` and skipped,
with a message, without one. ``make bench`` runs it.
"""

import os
import subprocess
import sys
import time

import control as ct
import numpy as np
import pytest
import reference_kernel
from c_reference import CStep, compiler

import resetlab as rl
from resetlab.paper import paper_case
from resetlab.units import hz_to_rad

DT = 30e-6
STEPS = 333_334  # a 10 s run at 30 us


def _case7():
    """paper_case(7) on the calibrated P-621.1CD model (package data)."""
    return paper_case(7), "calibrated P-621 plant"


@pytest.fixture(scope="module")
def setup():
    loop, which = _case7()
    dl = rl.discretise(loop, DT)
    rates, notes = {}, []
    yield dl, which, rates, notes
    k = rates.get("kernel, 1 run (1 core)")
    m = dl.matrices
    nnz = np.count_nonzero(np.vstack([m.F, m.H @ m.F]))
    print(f"\n\nCase 7 on the {which}: {m.n_states} states ({nnz} of "
          f"{(m.n_states + 5) * m.n_states} entries of [F; HF] nonzero), dt = {DT:g} s")
    for name, rate in rates.items():
        ratio = ""
        if k and name.startswith("hand-written C"):
            ratio = f"   kernel time / C time = {rate / k:.2f}"
        elif k and not name.startswith("kernel"):
            ratio = f"   kernel x {k / rate:,.1f}"
        print(f"  {name:40s} {rate:14,.0f} steps/s{ratio}")
    for line in notes:
        print("  " + line)


def _reference(n_steps):
    return np.sin(hz_to_rad(50.0) * np.arange(n_steps) * DT)


def _reset_step(m, z, e, prev, es):
    """The kernel's reset rule on ``z`` (in place); returns the new carried sign."""
    s = np.sign(es) if es != 0 else prev
    if s * prev < 0:
        sl = slice(m.reset_start, m.reset_start + m.reset_states)
        x = m.to_continuous @ z[sl] + m.half_input * e
        if np.any(m.gamma * x != x):
            z[sl] = m.to_discrete @ (m.gamma * x - m.half_input * e)
    return s


def _numpy_loop(dl, r):
    """The kernel's equations as a plain numpy loop, one step at a time."""
    m = dl.matrices
    z, prev = np.zeros(m.n_states), 0.0
    y = np.empty(r.size)
    for k in range(r.size):
        w = np.array([r[k], 0.0, 0.0])
        out = m.H @ z + m.J @ w
        y[k] = out[0]
        prev = _reset_step(m, z, out[1], prev, out[2])
        z = m.F @ z + m.G @ w
    return y


def _nlsys(dl):
    """The same loop as a discrete-time python-control nlsys (state: z and the carried sign)."""
    m = dl.matrices
    n = m.n_states

    def update(t, x, w, params):
        z = x[:n].copy()
        out = m.H @ z + m.J @ w
        s = _reset_step(m, z, out[1], x[n], out[2])
        return np.concatenate([m.F @ z + m.G @ w, [s]])

    def output(t, x, w, params):
        return m.H[0] @ x[:n] + m.J[0] @ w

    return ct.nlsys(update, output, states=n + 1, inputs=3, outputs=1, dt=DT, name="case7")


def test_kernel(benchmark, setup):
    dl, _, rates, _ = setup
    r = _reference(STEPS)
    rl.simulate(dl, r[:1000], DT)  # compiled (or loaded from the kernel cache) before timing
    res = benchmark.pedantic(rl.simulate, args=(dl, r, DT), rounds=7, iterations=1)
    rates["kernel, 1 run (1 core)"] = r.size / benchmark.stats.stats.min
    assert np.all(np.isfinite(res.y)) and res.reset_indices.size > 0


def test_kernel_hysteresis(benchmark, setup):
    """The kernel with a 64-play Prandtl-Ishlinskii operator between u and the plant (the
    tracking experiment's actuator): the slot's cost against the plain kernel's run."""
    dl, _, rates, notes = setup
    r = 0.2 * _reference(STEPS)
    op = rl.PrandtlIshlinskii.uniform(0.2 / 0.5233, 0.0274, 64)
    rl.simulate(dl, r[:1000], DT, input_nonlinearity=op)  # compiled before timing
    res = benchmark.pedantic(rl.simulate, args=(dl, r, DT),
                             kwargs={"input_nonlinearity": op}, rounds=5, iterations=1)
    rate = rates["kernel with 64-play hysteresis, 1 run"] = r.size / benchmark.stats.stats.min
    k = rates.get("kernel, 1 run (1 core)")
    if k:
        notes.append(f"the hysteresis slot: {k / rate:.2f} x the plain kernel's time per step")
    np.testing.assert_allclose(res.u_p, op.apply(np.asarray(res.u)), rtol=0,
                               atol=1e-12 * np.abs(res.u_p).max())


def test_c_reference(benchmark, setup):
    """The hand-written C step (sizes fixed at compile time, -O3 -march=native): the yardstick."""
    dl, _, rates, notes = setup
    if compiler() is None:
        notes.append("hand-written C step: skipped, no C compiler (cc) on this machine")
        pytest.skip("no C compiler (cc): the C reference step is not built")
    step = CStep(dl)
    r = _reference(STEPS)
    y, rst = benchmark.pedantic(step.run, args=(r,), rounds=7, iterations=1)
    rates["hand-written C step, 1 run"] = r.size / benchmark.stats.stats.min
    res = rl.simulate(dl, r)
    np.testing.assert_allclose(y, res.y, rtol=0, atol=1e-12 * np.abs(res.y).max())
    np.testing.assert_array_equal(np.flatnonzero(rst), res.reset_indices)


def test_previous_kernel(benchmark, setup):
    """The kernel before issue 9 (runtime sizes, dense sweep, check every step)."""
    dl, _, rates, _ = setup
    r = _reference(STEPS)
    reference_kernel.simulate_reference(dl.matrices, r[:1000])
    out = benchmark.pedantic(reference_kernel.simulate_reference, args=(dl.matrices, r),
                             rounds=3, iterations=1)
    rates["previous kernel, 1 run"] = r.size / benchmark.stats.stats.min
    res = rl.simulate(dl, r)
    np.testing.assert_allclose(out["y"], res.y, rtol=0, atol=1e-12 * np.abs(res.y).max())
    np.testing.assert_array_equal(out["reset_indices"], res.reset_indices)


def test_kernel_parallel(benchmark, setup):
    dl, _, rates, _ = setup
    refs = np.vstack([_reference(250_000)] * 8)
    res = benchmark.pedantic(rl.simulate_many, args=(dl, refs, DT), rounds=3, iterations=1)
    rates[f"kernel, 8 runs ({rl.sim.kernel._threads()} threads)"] = (
        refs.size / benchmark.stats.stats.min)
    np.testing.assert_array_equal(res[0].y, res[-1].y)


def _short_calls(dl, calls=300):
    """Times of ``calls`` 10-step simulate() calls [s] (all overhead: 10 steps take < 1 us)."""
    r = _reference(10)
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        rl.simulate(dl, r)
        times.append(time.perf_counter() - t0)
    return np.array(times)


def test_call_overhead(benchmark, setup):
    """The cost of a call beyond its steps, on an idle machine and with the other core busy
    (a spinning process started and ended here), and of simulate() on a DualLoop again."""
    dl, _, _, notes = setup
    rl.simulate(dl, _reference(10))
    benchmark.pedantic(_short_calls, args=(dl, 50), rounds=3, iterations=1)
    idle = _short_calls(dl)
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.2)
        loaded = _short_calls(dl)
    finally:
        busy.kill()
        busy.wait()
    loop = paper_case(7)
    r = _reference(10)
    t0 = time.perf_counter()
    rl.simulate(loop, r, DT)  # discretised (or found in the cache)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    rl.simulate(loop, r, DT)
    again = time.perf_counter() - t0
    for name, t in (("idle", idle), ("other core busy", loaded)):
        notes.append(f"call overhead ({name}): median {np.median(t) * 1e6:,.0f} us, "
                     f"99th percentile {np.percentile(t, 99) * 1e6:,.0f} us, "
                     f"max {t.max() * 1e6:,.0f} us")
    notes.append(f"simulate(DualLoop): first call {first * 1e3:.1f} ms, same loop again "
                 f"{again * 1e3:.2f} ms (discretised once); NUMBA_NUM_THREADS "
                 f"{os.environ.get('NUMBA_NUM_THREADS', 'unset')}")
    assert np.median(loaded) < 1e-3 and again < 1e-3


def test_python_control(benchmark, setup):
    dl, _, rates, _ = setup
    r = _reference(2000)
    sys_ = _nlsys(dl)
    t = np.arange(r.size) * DT
    w = np.vstack([r, 0 * r, 0 * r])
    resp = benchmark.pedantic(ct.input_output_response, args=(sys_, t, w), rounds=3,
                              iterations=1)
    rates["python-control nlsys"] = r.size / benchmark.stats.stats.min
    y = rl.simulate(dl, r, DT).y
    np.testing.assert_allclose(np.ravel(resp.outputs), y, rtol=1e-9, atol=1e-9 * np.abs(y).max())


def test_numpy_loop(benchmark, setup):
    dl, _, rates, _ = setup
    r = _reference(20_000)
    y = benchmark.pedantic(_numpy_loop, args=(dl, r), rounds=3, iterations=1)
    rates["numpy per-step loop"] = r.size / benchmark.stats.stats.min
    ref = rl.simulate(dl, r, DT).y
    np.testing.assert_allclose(y, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
