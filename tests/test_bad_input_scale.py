"""Scale that is said or handled, sampling checked, loops that refuse nonsense.

- A long plant delay is held in the kernel's ring buffer, not as thousands of states: a
  3000-sample delay simulates in seconds, exactly (the ZOH plant recursion driven by the
  simulated input, and the same loop with its delay as states where both can hold it);
  short delays (the suite's) keep their states and their numbers.
- A controller block discretised with Tustin whose pole or zero is at or above the Nyquist
  frequency warns (``resetlab.warnings.SamplingWarning``); the paper's seven loops do not.
- A reset trigger that is identically zero (``C_s = 0``, ``C_pre = 0``), a NaN or negative
  stability tolerance, an item of a sweep that cannot be pickled: refused, by name.

The table ``CASES`` has the format of ``tests/test_bad_input.py``: (id, call, exception type,
pattern the message must match).
"""

from __future__ import annotations

import threading
import time
import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

import resetlab as rl
from resetlab.paper import SAMPLE_TIME, paper_case
from resetlab.sim import discrete, kernel
from resetlab.sweep import SweepError, sweep
from resetlab.units import hz_to_rad
from resetlab.warnings import ResetlabWarning, SamplingWarning

DT = 1e-4  # Nyquist 5 kHz, 31416 rad/s
NYQUIST = np.pi / DT
G0 = ct.tf([1e4], [1.0, 20.0, 1e4])  # 100 rad/s, zeta = 0.1
CG = rl.design_cglp(np.deg2rad(20.0), 20.0, 10.0, gamma=0.0)
C = CG.linear_part * rl.pi_controller(0.05, 6.0)  # crossover near 0.3 rad/s: a long delay is fine
FRACTION = 0.3  # of a sample, beyond the whole samples of the delay


def _delayed(samples: int, **kw):
    """The small loop with a plant delay of ``samples + FRACTION`` samples after the hold's
    half sample (``tau - dt/2`` is what the discrete plant applies)."""
    plant = rl.DelayedPlant(G0, (samples + FRACTION) * DT + DT / 2)
    return rl.DualLoop(plant, None, C, reset=CG.reset_element, check_stability=False, **kw)


def _toy(**kw):
    """A mass-spring-damper (1000 rad/s) with a PI and a PFORE (stable, small)."""
    args = dict(plant=ct.tf([1e6], [1.0, 200.0, 1e6]), reset=rl.pfore(100.0, 1.0, 0.0),
                c_pos=rl.pi_controller(1.0, hz_to_rad(10.0)))
    args.update(kw)
    return rl.ResetLoop(**args)


def _strict(call):
    """``call()`` with a SamplingWarning raised as an error (for the table)."""
    def run():
        with warnings.catch_warnings():
            warnings.simplefilter("error", SamplingWarning)
            return call()
    return run


def _assign_zero_shaping():
    loop = _toy(shaping=rl.lead_lag(50.0, 500.0))
    loop.shaping = 0.0


def _square(x):
    return x * x


_LOCK = threading.Lock()


def _holding_a_lock():
    """A function that refers to a lock of its own (a closure: pickled by value, with it)."""
    lock = threading.Lock()
    return lambda x: lock


CASES = [
    # -- a reset trigger that is identically zero -----------------------------------------------
    ("ResetLoop shaping = 0", lambda: _toy(shaping=0), ValueError,
     r"shaping is identically zero \(C_s = 0\).*never resets"),
    ("ResetLoop shaping zero tf", lambda: _toy(shaping=ct.tf([0.0], [1.0, 1.0])), ValueError,
     "shaping is identically zero"),
    ("ResetLoop shaping ss with C = 0", lambda: _toy(shaping=ct.ss(-1.0, 1.0, 0.0, 0.0)),
     ValueError, "shaping is identically zero"),
    ("ResetLoop shaping zero data", lambda: _toy(shaping=ct.frd([0.0, 0.0], [1.0, 2.0])),
     ValueError, "shaping is identically zero"),
    ("DualLoop shaping = 0", lambda: rl.DualLoop(G0, None, C, reset=CG, shaping=0.0),
     ValueError, "shaping is identically zero"),
    ("shaping = 0 assigned later", _assign_zero_shaping, ValueError,
     "shaping is identically zero"),
    ("ResetLoop c_pre = 0 with a reset element", lambda: _toy(c_pre=0.0), ValueError,
     r"c_pre is identically zero \(C_pre = 0\).*never resets"),
    ("ResetLoop c_pre zero tf", lambda: _toy(c_pre=ct.tf([0.0], [1.0, 2.0])), ValueError,
     "c_pre is identically zero"),
    # -- the stability check's tolerance ---------------------------------------------------------
    ("check_stable NaN tol", lambda: _toy().check_stable(np.nan), ValueError,
     r"tol must be finite; got nan"),
    ("check_stable negative tol", lambda: _toy().check_stable(-1e-3), ValueError,
     r"tol must be >= 0 \[-\]; got -0\.001"),
    ("check_stable inf tol", lambda: _toy().check_stable(np.inf), ValueError,
     r"tol must be finite; got inf"),
    ("check_stable text tol", lambda: _toy().check_stable("1e-9"), TypeError,
     r"tol must be a real number; got '1e-9'"),
    # -- sampling: a block at or above Nyquist (pi/dt) -----------------------------------------
    ("c_pos pole above Nyquist", _strict(lambda: rl.discretise(
        _toy(c_pos=rl.pi_controller(1.0, 60.0) * rl.lowpass(3 * NYQUIST)), DT)),
     SamplingWarning, r"c_pos has a pole at 15000 Hz .* Nyquist frequency 5000 Hz"),
    ("damping notch above Nyquist", _strict(lambda: rl.discretise(
        _toy(damping=rl.notch(2 * NYQUIST, 1.0, 2.0), check_stability=False), DT)),
     SamplingWarning,
     r"damping has a (pole|zero) at 10000 Hz .* Nyquist frequency 5000 Hz"),
    ("tracking lead above Nyquist", _strict(lambda: rl.discretise(rl.DualLoop(
        G0, None, C * rl.lead_lag(1.5 * NYQUIST, 6 * NYQUIST), check_stability=False), DT)),
     SamplingWarning, r"tracking \(c_pos\) has a pole at 30000 Hz"),
    ("reset flow above Nyquist", _strict(lambda: rl.simulate_reset_element(
        rl.pfore(2 * NYQUIST, 1.0, 0.0), np.zeros(10), DT)), SamplingWarning,
     r"reset \(the reset element's flow\) has a zero at 20000 Hz .* Nyquist frequency 5000"),
    ("shaping above Nyquist", _strict(lambda: rl.simulate_reset_element(
        rl.clegg(), np.zeros(10), DT, shaping=rl.lowpass(1.5 * NYQUIST))), SamplingWarning,
     r"shaping has a pole at 7500 Hz .* Nyquist frequency 5000 Hz"),
    ("shaping as measured data, sampled", lambda: rl.simulate_reset_element(
        rl.clegg(), np.zeros(10), DT, shaping=ct.frd([1.0, 1.0], [1.0, 2.0])), TypeError,
     "shaping is measured frequency-response data .* no realisation to sample"),
    # -- a sweep whose items cannot travel to a worker -----------------------------------------
    ("sweep item not picklable", lambda: sweep(_square, [1, 2, _LOCK, 4], workers=2,
                                               progress=False), SweepError,
     r"item 2 of the sweep failed: TypeError: item 2 \(of type _thread\.lock\) cannot be "
     r"pickled"),
    ("sweep generator item", lambda: sweep(_square, [(x for x in range(3))], workers=2,
                                           processes=False, progress=False), SweepError,
     r"item 0 .*of type builtins\.generator\) cannot be pickled"),
    ("sweep item not picklable, scheduler never contacted", lambda: sweep(
        _square, [1, _LOCK], scheduler="tcp://127.0.0.1:9", progress=False), SweepError,
     r"item 1 .*cannot be pickled"),
    ("sweep function not picklable", lambda: sweep(_holding_a_lock(), [1], workers=2),
     TypeError, "function cannot be pickled to be sent to the Dask workers"),
]


@pytest.mark.slow
@pytest.mark.parametrize("call, exc, pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_clearly(call, exc, pattern, tmp_path):
    with pytest.raises(exc, match=pattern):
        call(tmp_path) if call.__code__.co_argcount else call()


def test_the_table_is_long_enough():
    assert len(CASES) >= 15
    assert len({c[0] for c in CASES}) == len(CASES)


# -- a long plant delay: a ring buffer ------------------------------------------------------------
def _reference(seconds: float):
    return rl.sine_reference(30.0, 1.0, seconds, DT)[1]


def _plant_output(plant: discrete.DiscretePlant, u: np.ndarray) -> np.ndarray:
    """``y`` of the ZOH plant with its delay, driven by ``u``: ``x[k+1] = phi x[k] +
    gamma_a u[k-m-1] + gamma_b u[k-m]``, ``y[k] = c x[k]`` (from rest)."""
    m = plant.delay_samples
    past = np.concatenate([np.zeros(m + 1), u])  # past[k + m + 1] = u[k]
    x = np.zeros(plant.n_states)
    y = np.empty(u.size)
    for k in range(u.size):
        y[k] = plant.c @ x
        x = plant.phi @ x + plant.gamma_a * past[k] + plant.gamma_b * past[k + 1]
    return y


@pytest.mark.slow
def test_a_delay_both_can_hold_is_the_same_in_the_ring_as_in_states(monkeypatch):
    """8 samples (and 0.3): as states (the default up to 64) and, with the limit lowered, 4 of
    them in the ring. The matrices are the states' with the ring's rows and columns out, entry
    for entry; the runs agree to rounding (the same reset instants), the poles too; and the
    ring's kernel is the one of every long delay with the same m mod 4 (3000 below)."""
    loop = _delayed(8)
    states = rl.discretise(loop, DT)
    assert states.matrices.ring_delay == 0 and states.plant.delay_samples == 8
    monkeypatch.setattr(discrete, "STATE_DELAY_LIMIT", 4)
    ring = rl.discretise(loop, DT)
    m = ring.matrices
    assert (m.ring_delay, m.n_states) == (4, states.matrices.n_states - 4)
    full = m.expanded()
    for name in ("F", "G", "H", "J", "H_er", "J_er", "to_continuous", "to_discrete",
                 "half_input", "gamma"):
        assert_array_equal(getattr(full, name), getattr(states.matrices, name), err_msg=name)
    assert full.reset_start == states.matrices.reset_start
    r = _reference(1.0)
    a, b = rl.simulate(states, r), rl.simulate(ring, r)
    assert a.reset_indices.size >= 9
    assert_array_equal(a.reset_indices, b.reset_indices)
    for s in ("y", "e", "e_s", "u", "u_r"):
        scale = np.max(np.abs(getattr(a, s)))
        assert_allclose(getattr(b, s), getattr(a, s), rtol=0, atol=1e-13 * scale, err_msg=s)
    assert_allclose(np.sort_complex(ring.closed_loop_poles()),
                    np.sort_complex(states.closed_loop_poles()), rtol=1e-9, atol=1e-12)
    long = rl.discretise(_delayed(3000), DT).matrices
    assert kernel.pack(long).key == kernel.pack(m).key


@pytest.mark.slow
def test_a_diverging_loop_fails_at_the_same_step_with_a_ring(monkeypatch):
    """400 times the gain: unstable with its 8.3-sample delay. The divergence check (every 64
    steps, then a replay step by step) finds the same step and state magnitude with 4 of the
    samples in the ring (their values count; the replay reads the ring as it was)."""
    loop = rl.DualLoop(rl.DelayedPlant(G0, (8 + FRACTION) * DT + DT / 2), None, 400 * C,
                       reset=CG.reset_element, check_stability=False)
    failures = []
    for limit in (64, 4):
        monkeypatch.setattr(discrete, "STATE_DELAY_LIMIT", limit)
        dl = rl.discretise(loop, DT)
        assert dl.matrices.ring_delay == (0 if limit == 64 else 4)
        with pytest.raises(rl.SimulationDivergedError) as info:
            rl.simulate(dl, _reference(1.0))
        failures.append((info.value.step, info.value.norm))
    assert failures[0] == failures[1]


@pytest.mark.slow
def test_a_3000_sample_delay_runs_in_seconds_and_exactly():
    """0.3 s of delay at 0.1 ms: 3000 states before, a kernel of millions of terms; now a dozen
    states and the ring. The plant output is the ZOH recursion of the simulated input, delayed
    by 3000.3 samples (the first 3000 samples: 0). Timed once the kernel is compiled (once
    per machine, a second or so: it serves every long delay of the loop, 3004 here)."""
    rl.simulate(_delayed(3004), _reference(0.01), DT)
    start = time.perf_counter()
    dl = rl.discretise(_delayed(3000), DT)
    res = rl.simulate(dl, _reference(1.0))
    elapsed = time.perf_counter() - start
    assert dl.plant.delay_samples == 3000 and dl.matrices.ring_delay >= 2990
    assert dl.matrices.n_states < 20
    assert elapsed < 5.0, f"{elapsed:.1f} s"
    assert np.all(res.y[:3001] == 0) and np.max(np.abs(res.y)) > 0.1
    assert_allclose(res.y, _plant_output(dl.plant, res.u), rtol=0,
                    atol=1e-12 * np.max(np.abs(res.y)))


@pytest.mark.slow
@settings(max_examples=12, deadline=None)
@given(quarter=st.integers(17, 1250))
def test_random_long_delays_are_exact(quarter):
    """Delays of 4j (+ 0.3) samples, 68 to 5000: one kernel for all (the same m mod 4), and the
    plant's output is the ZOH recursion of the simulated input with that delay."""
    dl = rl.discretise(_delayed(4 * quarter), DT)
    res = rl.simulate(dl, _reference(0.6))
    assert dl.matrices.ring_delay > 0
    assert_allclose(res.y, _plant_output(dl.plant, res.u), rtol=0,
                    atol=1e-12 * max(np.max(np.abs(res.y)), 1e-300))


def test_short_delays_keep_their_states_and_the_suite_its_numbers():
    """The suite's stage (200 us at 30 us: 6 samples after the hold's half) and up to 64
    samples: the delay buffer is states, as it always was (no ring)."""
    stage = rl.discretise(paper_case(7), SAMPLE_TIME)
    assert stage.plant.delay_samples == 6 and stage.matrices.ring_delay == 0
    assert rl.discretise(_delayed(64), DT).matrices.ring_delay == 0
    assert rl.discretise(_delayed(65), DT).matrices.ring_delay > 0


# -- sampling checked -----------------------------------------------------------------------------
def test_a_block_above_nyquist_warns_naming_it():
    with pytest.warns(SamplingWarning) as caught:
        dl = rl.discretise(_toy(c_pos=rl.pi_controller(1.0, 60.0) * rl.lowpass(2 * NYQUIST)), DT)
    text = str(caught[0].message)
    assert "c_pos has a pole at 10000 Hz" in text and "Nyquist frequency 5000 Hz" in text
    assert "pi/dt = 31415.9 rad/s" in text and "dt = 0.0001 s" in text
    assert issubclass(caught[0].category, ResetlabWarning)
    assert caught[0].filename == __file__  # the caller's line
    assert dl.c_pos.nstates == 2  # discretised all the same (distorted, not wrong)


def test_a_notch_at_nyquist_warns_and_one_below_does_not():
    notch = rl.notch(NYQUIST, 2.0, 1.0)
    with pytest.warns(SamplingWarning, match=r"damping has a (pole|zero) at 5000 Hz"):
        rl.discretise(_toy(damping=notch, check_stability=False), DT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rl.discretise(_toy(damping=rl.notch(0.9 * NYQUIST, 2.0, 1.0), check_stability=False),
                      DT)


def test_the_reset_flow_and_the_shaping_filter_are_checked():
    fast = rl.pfore(1.2 * NYQUIST, 1.0, 0.0)
    with pytest.warns(SamplingWarning, match=r"reset \(the reset element's flow\) has a"):
        rl.discretise(_toy(reset=fast, check_stability=False), DT)
    with pytest.warns(SamplingWarning, match="shaping has a zero at 10000 Hz"):
        rl.discretise(_toy(shaping=rl.lead_lag(2 * NYQUIST, 0.5 * NYQUIST)), DT)


@pytest.mark.slow
def test_the_paper_loops_do_not_warn():
    """The seven cases at 30 us: every block below 8 kHz, Nyquist 16.7 kHz."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for k in range(1, 8):
            rl.discretise(paper_case(k), SAMPLE_TIME)


@pytest.mark.slow
@settings(max_examples=40, deadline=None)
@given(ratio=st.floats(0.01, 100.0).filter(lambda x: abs(x - 1.0) > 1e-6))
def test_warns_exactly_when_the_lowpass_is_at_or_above_nyquist(ratio):
    loop = _toy(c_pos=rl.pi_controller(1.0, 60.0) * rl.lowpass(ratio * NYQUIST),
                check_stability=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rl.discretise(loop, DT)
    sampling = [w for w in caught if issubclass(w.category, SamplingWarning)]
    assert len(caught) == len(sampling)
    assert len(sampling) == (1 if ratio > 1.0 else 0)


def test_sampling_unchecked_is_per_thread_and_leaves_the_filters_alone():
    """Inside ``sampling_unchecked`` this thread's discretisations do not warn, another
    thread's still do (it waits inside the block while the other discretises), nested blocks
    keep it off until the outer one ends, and the process's warning filters are unchanged."""
    loop = _toy(c_pos=rl.pi_controller(1.0, 60.0) * rl.lowpass(2 * NYQUIST))
    filters = list(warnings.filters)
    inside, done = threading.Event(), threading.Event()
    other: list = []

    def unchecked():
        with rl.sim.sampling_unchecked():
            with rl.sim.sampling_unchecked():
                pass
            rl.discretise(loop, DT)  # still unchecked after the inner block
            inside.set()
            done.wait(60)

    def checked():
        inside.wait(60)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            rl.discretise(loop, DT)
        other.extend(w.category for w in caught)
        done.set()

    with warnings.catch_warnings(record=True) as mine:
        warnings.simplefilter("always")
        threads = [threading.Thread(target=unchecked), threading.Thread(target=checked)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(120)
    assert other == [SamplingWarning]
    assert not [w for w in mine if issubclass(w.category, SamplingWarning)]
    assert warnings.filters == filters
    with pytest.warns(SamplingWarning, match="c_pos has a pole at 10000 Hz"):
        rl.discretise(loop, DT)  # checked again after the block


# -- the sweep's serial path needs no pickling ---------------------------------------------
def test_a_serial_sweep_takes_items_that_cannot_be_pickled():
    assert sweep(lambda x: x is _LOCK, [1, _LOCK], workers=1) == [False, True]
