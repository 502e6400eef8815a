"""Simulation of the sampled closed loop: one run, many runs, a reset element alone.

Any :class:`~resetlab.loop.ResetLoop` is simulated: ``e = r - y_m``, ``e_r = C_pre e``,
the reset element ``u_r = R(e_r)`` reset where the trigger ``C_s e_r`` changes sign,
``u_t = C_pos (u_r + C_par e_r)``, plant input ``u = u_t - C_d y_m + d``; the paper's
:class:`~resetlab.loop.DualLoop` (Fig. 2: ``C_pre = 1``, no ``C_par``, ``C_pos = C_t``)
is its special case and runs exactly as it always did. The loop is discretised by
:func:`resetlab.sim.discretise` (Tustin controllers, exact ZOH plant with its delay;
see :mod:`resetlab.sim.discrete`) and run by the compiled kernel of
:mod:`resetlab.sim.kernel`. A run whose
largest state magnitude exceeds :data:`DIVERGENCE_BOUND` or is not finite
raises :class:`SimulationDivergedError`. The sample time is explicit: it is
the discretised loop's, or ``dt`` when a continuous loop is given.

Stage effects beyond the linear plant: ``input_nonlinearity`` puts an actuator hysteresis
(a :class:`resetlab.PrandtlIshlinskii` operator) between the commanded input ``u`` and the
plant, which is then driven by ``u_p = Phi(u)`` (recorded as ``u_p``); ``noise`` takes the
measurement noise as samples, e.g. coloured noise from :func:`resetlab.noise_from_psd`.

Discretise once, simulate many times: :func:`resetlab.sim.discretise` returns the
reusable :class:`~resetlab.sim.discrete.DiscreteLoop`. A continuous ResetLoop (DualLoop
included) is accepted too; it is discretised through a small cache keyed by its class
and the contents of its blocks (:func:`resetlab.sim.discretise`, Notes), so passing
the same loop again costs no second discretisation.

Speed: one run executes in the calling thread (13-17 million steps/s for the paper's
30-state loop on one core of the project's machine, 0.6 of the time of a hand-written C
step, ``make bench``); many runs are spread over the cores by threads; a call costs some
50 us beyond its steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import describe, finite_scalar, numeric_array, positive_scalar, rng_seed
from ..hysteresis import PrandtlIshlinskii
from ..loop import ResetLoop
from ..reset import ResetElement
from . import kernel
from .discrete import DiscreteLoop, discretise_reset_element, shared_discretisation

__all__ = [
    "DIVERGENCE_BOUND",
    "SimulationResult",
    "SimulationDivergedError",
    "simulate",
    "simulate_many",
    "simulate_reset_element",
    "as_discrete",
    "common_dt",
    "noise_source",
    "simulate_runs",
]

#: A run stops and raises once any state magnitude exceeds this bound (or is not finite).
DIVERGENCE_BOUND = 1e12


class SimulationDivergedError(RuntimeError):
    """A simulated closed loop diverged (a state beyond the bound, or not finite).

    Parameters
    ----------
    run : int
        Index of the run in the call.
    step : int
        The sample whose update left the bound.
    dt : float
        Sample time [s].
    norm : float
        Largest state magnitude then (inf if not finite).
    bound : float
        The bound, :data:`DIVERGENCE_BOUND`.

    Attributes
    ----------
    run, step : int
        As given.
    time : float
        ``step dt`` [s].
    norm : float
        As given.
    """

    def __init__(self, run: int, step: int, dt: float, norm: float, bound: float) -> None:
        self.run, self.step, self.time, self.norm = run, step, step * dt, norm
        what = "is not finite" if not np.isfinite(norm) else f"exceeds {bound:.3g}"
        super().__init__(
            f"the closed loop diverged in run {run} at step {step} (t = {step * dt:.6g} s): "
            f"max |state| = {norm:.6g} {what}; check the loop's stability "
            "(DiscreteLoop.closed_loop_poles) and the reference amplitude")


# -- results ----------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Sampled signals of one simulated run (arrays of one sample per step).

    Attributes
    ----------
    t : ndarray
        Sample times ``k dt`` [s].
    r, e, e_s, u, u_r, y : ndarray
        Reference, error ``r - y_m``, reset trigger ``C_s e_r``, plant input,
        reset-element output ``R(e_r)`` (``e_r = C_pre e``; ``e_r`` itself for a
        linear loop, so ``e`` without ``C_pre``) and plant output (without noise)
        [plant output units; ``u`` in plant input units].
    reset_indices : ndarray of int
        Samples where a reset changed the state.
    reset_times : ndarray
        ``t[reset_indices]`` [s].
    dt : float
        Sample time [s].
    has_reset : bool
        False for a linear loop (``reset=None``).
    u_p : ndarray or None
        The plant's actual input ``Phi(u)`` when the run had an input nonlinearity
        (``input_nonlinearity`` of :func:`simulate`), else None (the plant's input is ``u``).
    """

    t: NDArray[np.float64]
    r: NDArray[np.float64]
    e: NDArray[np.float64]
    e_s: NDArray[np.float64]
    u: NDArray[np.float64]
    u_r: NDArray[np.float64]
    y: NDArray[np.float64]
    reset_indices: NDArray[np.intp]
    reset_times: NDArray[np.float64]
    dt: float
    has_reset: bool
    u_p: NDArray[np.float64] | None = None


def _reference(reference: ArrayLike, name: str, ndim: int) -> NDArray[np.float64]:
    arr = numeric_array(reference, name, "an array of real numbers")
    if arr.ndim != ndim:
        shape = "1-D (samples)" if ndim == 1 else "2-D (runs, samples)"
        raise ValueError(f"{name} must be {shape}; got shape {arr.shape}")
    if arr.shape[-1] < 2 or arr.size == 0:
        raise ValueError(f"{name} must hold at least 2 samples per run; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.reshape(-1)))[0])
        raise ValueError(f"{name} must be finite; got {float(arr.reshape(-1)[bad])!r} at flat "
                         f"index {bad}")
    return np.array(arr, dtype=float, order="C", copy=True)  # the result holds it


def as_discrete(loop: object, dt: float | None, name: str) -> DiscreteLoop:
    """``loop`` as a DiscreteLoop: a ResetLoop discretised at ``dt``, a DiscreteLoop checked.

    The batch-run API (with :func:`common_dt`, :func:`noise_source` and
    :func:`simulate_runs`) for callers that build their own runs, such as
    :mod:`resetlab.experiment`. A ResetLoop's discretisation is shared
    (:func:`resetlab.sim.discrete.shared_discretisation`): read it, never change it.

    Parameters
    ----------
    loop : ResetLoop or DiscreteLoop
        The loop.
    dt : float or None
        Sample time [s], > 0: required for a ResetLoop; for a DiscreteLoop None or its own.
    name : str
        The argument's name in error messages.

    Returns
    -------
    DiscreteLoop

    Raises
    ------
    TypeError
        If ``loop`` is neither.
    ValueError
        If ``dt`` is missing for a ResetLoop, not > 0, or not the DiscreteLoop's.
    """
    if isinstance(loop, DiscreteLoop):
        if dt is not None and not np.isclose(positive_scalar(dt, "dt", unit="s"), loop.dt,
                                             rtol=1e-12, atol=0.0):
            raise ValueError(f"dt={dt!r} s does not match the discretisation of {name} "
                             f"(dt={loop.dt!r} s); pass dt=None or discretise again")
        return loop
    if not isinstance(loop, ResetLoop):
        raise TypeError(f"{name} must be a ResetLoop (DualLoop included) or a DiscreteLoop; "
                        f"got {type(loop).__name__}")
    if dt is None:
        raise ValueError(f"dt is required to discretise {name} (a continuous "
                         f"{type(loop).__name__}): pass the sample time [s], or a DiscreteLoop "
                         "from resetlab.discretise")
    return shared_discretisation(loop, positive_scalar(dt, "dt", unit="s"))


def common_dt(loops: Sequence[DiscreteLoop]) -> float:
    """The one sample time of ``loops`` [s].

    Parameters
    ----------
    loops : sequence of DiscreteLoop
        The loops of one call.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If the loops have different sample times.
    """
    dts = {lp.dt for lp in loops}
    if len(dts) != 1:
        raise ValueError(f"every loop of one call must have the same dt; got {sorted(dts)} s")
    return dts.pop()


def noise_source(noise_std: float, seed: int | None) -> tuple | None:
    """The measurement noise's generator: None for no noise, else ``(default_rng(seed), std)``.

    Parameters
    ----------
    noise_std : float
        Standard deviation [plant output units], finite and >= 0 (0: no noise).
    seed : int or None
        Seed of ``numpy.random.default_rng``, an integer >= 0 or None (checked on every
        call, with noise or without).

    Returns
    -------
    tuple or None
        ``(generator, noise_std)``, or None when ``noise_std`` is 0.

    Raises
    ------
    TypeError
        If ``noise_std`` is not a real number or ``seed`` not None or an integer.
    ValueError
        If ``noise_std`` is negative or not finite, or ``seed`` negative.
    """
    seed = rng_seed(seed)
    std = finite_scalar(noise_std, "noise_std")
    if std < 0:
        raise ValueError(f"noise_std must be >= 0 [plant output units]; got {std!r}")
    if std == 0:
        return None
    return np.random.default_rng(seed), std


def _noise(noise_std: float, seed, shape: tuple) -> NDArray[np.float64]:
    source = noise_source(noise_std, seed)
    if source is None:
        return np.zeros((0, 0))
    rng, std = source
    return rng.normal(0.0, std, size=shape)


def _noise_arg(noise: ArrayLike | None, noise_std: float, seed, shape: tuple
               ) -> NDArray[np.float64]:
    """The measurement noise: the samples given (``noise``), or drawn (``noise_std``)."""
    rng_seed(seed)  # a bad seed is refused with noise or without
    if noise is None:
        return _noise(noise_std, seed, shape)
    if finite_scalar(noise_std, "noise_std") != 0:
        raise ValueError(f"give the noise either as samples (noise) or as a level (noise_std), "
                         f"not both; got noise_std={noise_std!r} with noise samples")
    if seed is not None:
        raise ValueError(f"seed draws the noise of noise_std; with noise samples it has no "
                         f"effect: pass seed=None (got seed={seed!r})")
    return _disturbance(noise, shape, "noise")


def _nonlinearity(obj) -> tuple | None:
    """The kernel's ``(thresholds, weights, linear_weight, gain)`` of an input nonlinearity."""
    if obj is None:
        return None
    if not isinstance(obj, PrandtlIshlinskii):
        raise TypeError("input_nonlinearity must be None or a resetlab.PrandtlIshlinskii "
                        f"operator; got {describe(obj)}")
    return (obj.thresholds, obj.weights, obj.linear_weight, obj.gain)


def _disturbance(disturbance: ArrayLike | None, shape: tuple, name: str = "disturbance"
                 ) -> NDArray[np.float64]:
    if disturbance is None:
        return np.zeros((0, 0))
    d = _reference(disturbance, name, np.ndim(disturbance))
    if d.ndim == 1 and d.shape[0] == shape[1]:
        d = np.tile(d, (shape[0], 1))  # a writable copy: one kernel signature for all calls
    if d.shape != shape:
        raise ValueError(f"{name} must have the reference's shape {shape} (or one row of "
                         f"{shape[1]} samples); got shape {d.shape}")
    return d


def _run(loops: Sequence[DiscreteLoop], run_loop: NDArray, R: NDArray, dt: float,
         noise: NDArray, dist: NDArray, nonlinearity: tuple | None = None
         ) -> tuple[SimulationResult, ...]:
    """Run the kernel on the rows of ``R`` (all of one length) and wrap each run."""
    runs, N = R.shape
    return _run_flat(loops, run_loop, R.reshape(-1), np.arange(runs) * N, np.full(runs, N), dt,
                     noise.reshape(-1), dist.reshape(-1), nonlinearity)


def _run_flat(loops: Sequence[DiscreteLoop], run_loop: NDArray, R: NDArray, offset: NDArray,
              length: NDArray, dt: float, noise: NDArray, dist: NDArray,
              nonlinearity: tuple | None = None) -> tuple[SimulationResult, ...]:
    """Run ``i`` on ``R[offset[i]:offset[i] + length[i]]`` (flat arrays, any lengths)."""
    total = R.size
    Y, E, ES, UR, U = (np.empty(total) for _ in range(5))
    UP = np.empty(total) if nonlinearity is not None else None
    runs = len(offset)
    RIDX = np.empty(total, dtype=np.int64)  # untouched pages cost nothing
    NRES = np.zeros(runs, dtype=np.int64)
    fail_step = np.full(runs, -1, dtype=np.int64)
    fail_norm = np.zeros(runs)
    kernel.run([kernel.pack(lp.matrices) for lp in loops], run_loop, offset, length, R, noise,
               dist, float(DIVERGENCE_BOUND), Y, E, ES, UR, U, RIDX, NRES, fail_step, fail_norm,
               nonlinearity=nonlinearity, UP=UP)
    bad = np.flatnonzero(fail_step >= 0)
    if bad.size:
        i = int(bad[0])
        raise SimulationDivergedError(i, int(fail_step[i]), dt, float(fail_norm[i]),
                                      DIVERGENCE_BOUND)
    for arr in (R, Y, E, ES, UR, U) + (() if UP is None else (UP,)):
        arr.setflags(write=False)
    out = []
    for i in range(runs):
        a, n = int(offset[i]), int(length[i])
        t = _times(n, dt)
        sl = slice(a, a + n)
        idx = RIDX[a:a + int(NRES[i])].copy()
        out.append(SimulationResult(t, R[sl], E[sl], ES[sl], U[sl], UR[sl], Y[sl], idx, t[idx],
                                    dt, loops[run_loop[i]].reset is not None,
                                    None if UP is None else UP[sl]))
    return tuple(out)


_TIMES: dict[tuple[int, float], NDArray] = {}


def _times(n: int, dt: float) -> NDArray[np.float64]:
    """``arange(n) dt``, read-only, shared by the results of the last few lengths."""
    t = _TIMES.get((n, dt))
    if t is None:
        t = np.arange(n) * dt
        t.setflags(write=False)
        if len(_TIMES) >= 8:
            _TIMES.pop(next(iter(_TIMES)))
        _TIMES[(n, dt)] = t
    return t


def simulate_runs(loops: Sequence[DiscreteLoop], run_loop: Sequence[int],
                  references: Sequence[NDArray], noise: NDArray | None = None,
                  input_nonlinearity: PrandtlIshlinskii | None = None
                  ) -> tuple[SimulationResult, ...]:
    """Runs of any lengths in one kernel call: ``references[i]`` through ``loops[run_loop[i]]``.

    The references are taken as built by the caller (finite, 1-D: nothing is checked
    again), as :mod:`resetlab.experiment` builds them; the runs are spread over the cores.

    Parameters
    ----------
    loops : sequence of DiscreteLoop
        The loops, of one sample time.
    run_loop : sequence of int
        Per run, the index of its loop in ``loops``.
    references : sequence of ndarray
        Per run, its reference ``r[k]`` [plant output units].
    noise : ndarray, optional
        Measurement noise, flat: the references' samples run after run (None: no noise).
    input_nonlinearity : PrandtlIshlinskii, optional
        The actuator's hysteresis, as for :func:`simulate` (each run from its virgin state).

    Returns
    -------
    tuple of SimulationResult
        One per run, in order.

    Raises
    ------
    ValueError
        If the loops have different sample times or ``noise`` has another number of
        samples than the references together.
    SimulationDivergedError
        If a run diverges.
    """
    dt = common_dt(loops)
    length = np.array([len(r) for r in references], dtype=np.int64)
    offset = np.concatenate([[0], np.cumsum(length)[:-1]]).astype(np.int64)
    R = np.ascontiguousarray(np.concatenate(references), dtype=float)
    nz = np.zeros(0) if noise is None else np.ascontiguousarray(noise, dtype=float)
    if nz.size not in (0, R.size):
        raise ValueError(f"noise must have {R.size} samples; got {nz.size}")
    return _run_flat(loops, np.asarray(run_loop, dtype=np.int64), R, offset, length, dt, nz,
                     np.zeros(0), _nonlinearity(input_nonlinearity))


def simulate(loop: ResetLoop | DiscreteLoop, reference: ArrayLike, dt: float | None = None, *,
             noise_std: float = 0.0, disturbance: ArrayLike | None = None,
             seed: int | None = None, noise: ArrayLike | None = None,
             input_nonlinearity: PrandtlIshlinskii | None = None) -> SimulationResult:
    """Simulate the sampled closed loop of a ResetLoop (paper Fig. 2 for a DualLoop).

    Parameters
    ----------
    loop : ResetLoop or DiscreteLoop
        The loop, any :class:`~resetlab.loop.ResetLoop` (DualLoop included;
        discretised here at ``dt``), or one discretised by :func:`~resetlab.sim.discrete.discretise`
        (reusable: discretise once, simulate many times).
    reference : array_like, 1-D
        Reference ``r[k]`` at ``t = k dt`` [plant output units], finite.
    dt : float, optional
        Sample time [s], > 0; required for a ResetLoop, and for a DiscreteLoop
        either None or its own ``dt``.
    noise_std : float
        Standard deviation of Gaussian measurement noise on ``y`` [plant output
        units], >= 0 (0: none).
    disturbance : array_like, optional
        Input disturbance ``d[k]`` added to ``u`` [plant input units], same length.
    seed : int, optional
        Seed of the noise, an integer >= 0 (checked on every call, with noise or
        without): ``n = numpy.random.default_rng(seed).normal(0, noise_std,
        len(reference))``.
    noise : array_like, optional
        The measurement noise ``n[k]`` itself [plant output units], same length, finite
        (e.g. coloured noise from :func:`resetlab.noise_from_psd`); instead of
        ``noise_std``.
    input_nonlinearity : PrandtlIshlinskii, optional
        The actuator's rate-independent hysteresis between the commanded input ``u``
        and the plant: the plant is driven by ``u_p = Phi(u)`` (plays from 0 at the
        start), recorded as ``u_p`` of the result; the controllers still see ``y`` and
        give ``u`` as without it. None (default): the plant's input is ``u``.

    Returns
    -------
    SimulationResult
        The sampled signals ``r, e, e_s, u, u_r, y`` (and ``u_p``) and the reset instants.

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop (DualLoop included) or a DiscreteLoop, a block
        of the loop is measured frequency-response data (:func:`~resetlab.sim.discrete.discretise`),
        ``reference`` is not real numbers (text, booleans, complex numbers and
        Python objects are refused), ``seed`` is not None or an integer (checked with
        noise or without) or ``input_nonlinearity`` is not a PrandtlIshlinskii operator.
    ValueError
        If ``dt`` is missing for a ResetLoop or does not match a DiscreteLoop,
        ``reference`` is not 1-D and finite with at least 2 samples,
        ``noise_std < 0``, ``seed`` is negative, ``disturbance`` or ``noise`` has
        another length or is not finite, or ``noise`` is given with ``noise_std`` or
        ``seed``.
    SimulationDivergedError
        If a state exceeds :data:`DIVERGENCE_BOUND` or is not finite.

    Warns
    -----
    SamplingWarning
        When a continuous loop is discretised here and a block has a pole or a zero at
        or above the Nyquist frequency ``pi/dt`` (:func:`~resetlab.sim.discrete.discretise`).

    Notes
    -----
    The loop (paper Fig. 2 for a DualLoop), sampled as :mod:`resetlab.sim.discrete`
    describes; the element resets where the sampled trigger changes sign (paper Eq. 2).

    Examples
    --------
    The toy loop of :class:`resetlab.loop.DualLoop` tracking a 300 rad/s sine for
    3000 samples: two resets per period, and the first harmonic of the error is
    the describing-function prediction ``S_er,1`` within 1 %:

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> t, r = rl.sine_reference(300.0, 1.0, 0.3, 1e-4)
    >>> res = rl.simulate(loop, r, 1e-4)
    >>> res.t.size, rl.mean_resets_per_period(res, 300.0)
    (3000, 2.0)
    >>> s = rl.harmonic(res, 300.0, signal="e") / rl.harmonic(res, 300.0, signal="r")
    >>> round(abs(s), 3), round(abs(complex(loop.sensitivity([300.0])[0])), 3)
    (0.608, 0.603)
    """
    r = _reference(reference, "reference", 1)[None, :]
    dl = as_discrete(loop, dt, "loop")
    return _run([dl], np.zeros(1, dtype=np.int64), r, dl.dt,
                _noise_arg(noise, noise_std, seed, r.shape), _disturbance(disturbance, r.shape),
                _nonlinearity(input_nonlinearity))[0]


def simulate_many(loops: ResetLoop | DiscreteLoop | Sequence[ResetLoop | DiscreteLoop],
                  references: ArrayLike, dt: float | None = None, *, noise_std: float = 0.0,
                  disturbance: ArrayLike | None = None, seed: int | None = None,
                  noise: ArrayLike | None = None,
                  input_nonlinearity: PrandtlIshlinskii | None = None
                  ) -> tuple[SimulationResult, ...]:
    """Simulate many runs in one kernel call (runs spread over the cores by threads).

    Parameters
    ----------
    loops : ResetLoop, DiscreteLoop, or a sequence of them
        One loop for every run, or one loop per row of ``references`` (any
        ResetLoop, DualLoop included); each distinct loop object is discretised once.
    references : array_like, 2-D (runs, samples)
        One reference per row [plant output units], finite.
    dt, noise_std, seed
        As for :func:`simulate`; the noise of all runs is one draw
        ``default_rng(seed).normal(0, noise_std, references.shape)``.
    disturbance : array_like, optional
        Input disturbance: one row for all runs, or the shape of ``references``.
    noise : array_like, optional
        Measurement noise samples, one row for all runs or the shape of ``references``;
        instead of ``noise_std``.
    input_nonlinearity : PrandtlIshlinskii, optional
        As for :func:`simulate`, the same operator (each run from its virgin state).

    Returns
    -------
    tuple of SimulationResult
        One per row of ``references``.

    Raises
    ------
    TypeError
        As :func:`simulate`.
    ValueError
        As :func:`simulate`; also if ``loops`` is neither one loop nor one per row,
        or the loops have different ``dt``.
    SimulationDivergedError
        If a run diverges (the first such run is named).

    Warns
    -----
    SamplingWarning
        As :func:`simulate`.

    Examples
    --------
    The PI alone and with the CgLp, on the same 300 rad/s reference in one call
    (first harmonic of the error against ``|S_er,1|`` of each loop):

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> linear = rl.DualLoop(G, None, rl.pi_controller(0.3, 600.0))
    >>> t, r = rl.sine_reference(300.0, 1.0, 0.3, 1e-4)
    >>> runs = rl.simulate_many([linear, loop], np.vstack([r, r]), 1e-4)
    >>> [round(abs(rl.harmonic(res, 300.0, signal="e")), 3) for res in runs]
    [0.692, 0.608]
    >>> [round(float(abs(lp.sensitivity([300.0])[0])), 3) for lp in (linear, loop)]
    [0.688, 0.603]
    """
    R = _reference(references, "references", 2)
    if isinstance(loops, ResetLoop | DiscreteLoop):
        loops = [loops]
    elif not isinstance(loops, Sequence) or len(loops) not in (1, R.shape[0]):
        raise ValueError(f"loops must be one loop or a sequence of {R.shape[0]} loops (one per "
                         f"row of references); got {describe(loops)}")
    unique, index = {}, []
    for k, lp in enumerate(loops):
        key = id(lp)
        if key not in unique:
            unique[key] = (len(unique), as_discrete(lp, dt, f"loops[{k}]"))
        index.append(unique[key][0])
    run_loop = np.asarray(index * R.shape[0] if len(loops) == 1 else index, dtype=np.int64)
    discrete = [d for _, d in sorted(unique.values(), key=lambda v: v[0])]
    return _run(discrete, run_loop, R, common_dt(discrete),
                _noise_arg(noise, noise_std, seed, R.shape), _disturbance(disturbance, R.shape),
                _nonlinearity(input_nonlinearity))


def simulate_reset_element(reset: ResetElement, e_r: ArrayLike, dt: float, *,
                           shaping: ct.LTI | None = None) -> SimulationResult:
    """Simulate a reset element alone, in open loop, with the closed-loop kernel.

    The input ``e_r`` drives the Tustin-discretised element; its trigger is
    ``C_s e_r`` (``e_r`` without ``shaping``); the reset logic is the one of
    :func:`simulate`. In the result ``e = e_r``, ``u = u_r`` and ``y = 0``.

    Parameters
    ----------
    reset : ResetElement
        The element.
    e_r : array_like, 1-D
        Input samples at ``t = k dt`` [input units], finite, at least 2.
    dt : float
        Sample time [s], > 0.
    shaping : control.LTI, optional
        Continuous shaping filter ``C_s(s)`` in the trigger path.

    Returns
    -------
    SimulationResult
        With ``e = r = e_r``, ``e_s`` the trigger, ``u = u_r`` the element's output
        and ``y = 0``.

    Raises
    ------
    TypeError
        If ``reset`` is not a ResetElement or ``shaping`` not a python-control LTI (or is
        measured frequency-response data: it has no realisation).
    ValueError
        If ``dt`` is not > 0, ``e_r`` is not 1-D and finite, or ``shaping`` is not
        SISO continuous-time.

    Warns
    -----
    SamplingWarning
        If the element's flow or ``shaping`` has a pole or a zero at or above the
        Nyquist frequency ``pi/dt`` (:func:`~resetlab.sim.discrete.discretise`).

    Examples
    --------
    A Clegg integrator driven by a 10 Hz sine resets at every zero crossing of
    its input (at the first sample past it), and its output starts from zero there:

    >>> import numpy as np
    >>> from resetlab import clegg, simulate_reset_element, sine_reference
    >>> from resetlab.units import hz_to_rad
    >>> t, e = sine_reference(hz_to_rad(10.0), 1.0, 0.2, 1e-4)
    >>> res = simulate_reset_element(clegg(), e, 1e-4)
    >>> res.reset_times.round(4).tolist()
    [0.0501, 0.1001, 0.1501]
    >>> bool(np.all(np.abs(res.u_r[res.reset_indices]) < 1e-4))
    True
    """
    dl = discretise_reset_element(reset, shaping, dt)
    r = _reference(e_r, "e_r", 1)[None, :]
    return _run([dl], np.zeros(1, dtype=np.int64), r, dt, np.zeros((0, 0)), np.zeros((0, 0)))[0]
