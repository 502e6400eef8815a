"""Virtual experiments on the simulated closed loop: what a lab measures, on the simulator.

Where the hardware is not at hand, the sampled closed loop of :mod:`resetlab.sim`
(Tustin controllers, exact ZOH plant with its delay, resets where the sampled
trigger changes sign) stands in for the FPGA. This module does with it what a
lab does with the real loop:

- **Frequency responses from sine responses** (:func:`measure_responses`):
  the closed loop is driven by ``r = A sin(omega t)``, and after the transient
  the first harmonics ``R_1``, ``E_1``, ``Y_1`` of ``r``, ``e = r - y_m`` and
  the measured output ``y_m`` are taken over a whole number of periods that
  spans a whole number of samples (coherent sampling: the measurement
  frequencies are moved by at most half a DFT bin so that this holds). ``S_er = E_1/R_1``,
  ``T_yr = Y_1/R_1`` and the open loop ``L = Y_1/E_1``; the resets per period
  in the same window are counted.
- **Characteristics of sampled responses** (:meth:`MeasuredResponse.characteristics`,
  by :func:`resetlab.margins.loop_margins`): omega_b, PM, GM and omega_c
  located on measured points by linear interpolation in log-frequency of the
  magnitude in dB and the unwrapped phase, and :func:`refinement_frequencies`
  to measure again near each crossing.
- **Tracking** (:func:`tracking_rms`): RMS of ``e = r - y_m`` over whole
  steady-state periods of a symmetric triangle, without delay compensation.

Each of them takes the simulator's stage effects: an actuator hysteresis
(``input_nonlinearity``, a :class:`resetlab.PrandtlIshlinskii` operator) and, for the
tracking runs, measurement noise given as samples or a callable (``noise``), besides the
white noise of ``noise_std``.

Every steady-state window is :func:`resetlab.signals.steady_window`'s (the
last whole periods of a run). The sample time is the discretised loop's, or
``dt`` when continuous loops are given. Units: rad/s, s and the plant's
output unit inside, as everywhere in the library.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_frequencies, count, describe, positive_scalar, sample_counts
from .hysteresis import PrandtlIshlinskii
from .loop import ResetLoop
from .margins import LoopMargins, loop_margins
from .signals import (
    coherent_window,
    fourier_coefficient,
    rms_over_periods,
    steady_window,
    triangle_reference,
    whole_periods,
)
from .sim import DiscreteLoop, SimulationResult, simulate
from .sim.run import as_discrete, common_dt, noise_source, simulate_runs

__all__ = [
    "MeasuredResponse",
    "measure_responses",
    "measure_resets",
    "merge_responses",
    "refinement_frequencies",
    "tracking_run",
    "tracking_rms",
]

#: Samples held by one kernel call of :func:`measure_responses` (about 50 bytes each for the
#: six stored signals): more runs are split into several calls.
MAX_BATCH_SAMPLES = 2_000_000


# -- results --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class MeasuredResponse:
    """First harmonics of simulated steady-state sine responses of one loop.

    Attributes
    ----------
    omega : ndarray
        Measurement frequencies [rad/s], increasing (coherent: see :func:`coherent_window`).
    R1, E1, Y1 : ndarray, complex
        First harmonics ``c`` (``x ~ |c| sin(omega t + angle c)``) of the reference,
        the error ``e = r - y_m`` and the measured output ``y_m`` (``= y`` without
        noise) [plant output units]; ``E1 = R1 - Y1``.
    resets_per_period : ndarray
        Mean number of resets per period in the measurement window (0 for a linear loop).
    peak_error : ndarray
        ``max |e|`` over the window divided by ``|R_1|``: the time-domain
        counterpart of the pseudo-sensitivity magnitude (all harmonics).
    periods : ndarray of int
        Whole periods in each measurement window.
    has_reset : bool
        False for a linear loop.
    """

    omega: NDArray[np.float64]
    R1: NDArray[np.complex128]
    E1: NDArray[np.complex128]
    Y1: NDArray[np.complex128]
    resets_per_period: NDArray[np.float64]
    peak_error: NDArray[np.float64]
    periods: NDArray[np.int_]
    has_reset: bool

    @property
    def S(self) -> NDArray[np.complex128]:
        """Measured error sensitivity ``S_er = E_1/R_1``."""
        return self.E1 / self.R1

    @property
    def T(self) -> NDArray[np.complex128]:
        """Measured closed loop ``T_yr = Y_1/R_1``."""
        return self.Y1 / self.R1

    @property
    def L(self) -> NDArray[np.complex128]:
        """Measured open loop ``L = Y_1/E_1``."""
        return self.Y1 / self.E1

    @property
    def multiple_resets(self) -> NDArray[np.bool_]:
        """True where more than two resets per period occurred (HOSIDF assumption broken)."""
        return self.resets_per_period > 2.0 + 1e-9

    def max_resets_near(self, omega: float, span: float = 0.05) -> float:
        """Largest resets per period measured within ``omega (1 +- span)`` [rad/s].

        Parameters
        ----------
        omega : float
            Centre angular frequency [rad/s], > 0, or nan.
        span : float
            Relative half-width of the interval [-], > 0.

        Returns
        -------
        float
            Resets per period [-]; nan when no point lies there, or ``omega`` is nan
            (e.g. ``omega_pc`` without a phase crossover).

        Raises
        ------
        ValueError
            If ``omega`` (not nan) or ``span`` is not > 0.
        """
        if isinstance(omega, numbers.Real) and math.isnan(omega):
            return float("nan")
        w = positive_scalar(omega, "omega")
        near = np.abs(np.log(self.omega / w)) <= np.log1p(positive_scalar(span, "span", "-"))
        return float(self.resets_per_period[near].max()) if near.any() else float("nan")

    def characteristics(self, band_db: float = 3.0) -> LoopMargins:
        """Crossover, margins and bandwidth of the measured ``L`` and ``T``.

        :func:`resetlab.margins.loop_margins` on the measured points (linear
        interpolation in log-frequency), with ``omega_c``.

        Parameters
        ----------
        band_db : float
            Half-width of the closed-loop band [dB], > 0.

        Returns
        -------
        LoopMargins

        Raises
        ------
        ValueError
            If the measured points do not bracket the 0 dB crossing of ``|L|``, or
            ``|T|`` starts outside the band or never leaves it.
        """
        return loop_margins(self.omega, self.L, self.T, band_db=band_db)


def _period(omega: ArrayLike) -> NDArray | float:
    """Period [s] of the angular frequency ``omega`` [rad/s]."""
    return 2.0 * np.pi / np.asarray(omega, dtype=float)


def _batches(lengths: NDArray, limit: int) -> list[NDArray]:
    """Consecutive run indices grouped so that each group's total length is <= limit (a
    longer run alone). Each run keeps its own length: nothing is padded."""
    groups, current, total = [], [], 0
    for i, n in enumerate(lengths):
        if current and total + n > limit:
            groups.append(np.array(current))
            current, total = [], 0
        current.append(i)
        total += int(n)
    groups.append(np.array(current))
    return groups


def _harmonics(res: SimulationResult, omega: float, periods: int) -> tuple:
    sl, _ = steady_window(res.t.size, res.dt, omega, periods=periods)
    t = res.t[sl]
    # the measured output y_m = r - e (y plus the sensor noise), as a lab records it
    r1, e1, y1 = (fourier_coefficient(x[sl], t, omega, 1) for x in (res.r, res.e, res.r - res.e))
    return (r1, e1, y1, _resets_in_window(res, sl, periods), float(np.max(np.abs(res.e[sl]))))


def _resets_in_window(res: SimulationResult, window: slice, periods: int) -> float:
    """Resets per period in ``window``, the steady window of a run (its last ``periods``
    periods, :func:`resetlab.signals.steady_window`)."""
    return np.count_nonzero(res.reset_indices >= window.start) / periods


def measure_responses(loops: ResetLoop | DiscreteLoop | Sequence[ResetLoop | DiscreteLoop],
                      omega: ArrayLike, *, amplitude: float = 1.0, dt: float | None = None,
                      settle: float = 0.15, settle_periods: int = 2, min_periods: int = 4,
                      min_window: float = 0.02, noise_std: float = 0.0, seed: int | None = None,
                      input_nonlinearity: PrandtlIshlinskii | None = None
                      ) -> tuple[MeasuredResponse, ...]:
    """Measure ``S_er``, ``T_yr`` and ``L`` of each loop from simulated sine responses.

    Every (loop, frequency) pair is one run of ``r = amplitude sin(omega' t)``
    from rest: first ``max(settle, settle_periods/f)`` seconds of transient,
    then a window of whole periods (at least ``min_periods`` and
    ``min_window`` seconds) at the coherent frequency ``omega'``
    (:func:`coherent_window`); each run is exactly that long, so its result does not
    depend on the other runs of the call. The runs go through the simulation kernel a
    few calls at a time (threads over the cores).

    Parameters
    ----------
    loops : ResetLoop, DiscreteLoop, or a sequence of them
        The loops to measure: any :class:`~resetlab.loop.ResetLoop` (DualLoop
        included; each discretised once at ``dt``) or DiscreteLoop.
    omega : array_like, 1-D
        Target frequencies [rad/s], > 0, below Nyquist.
    amplitude : float
        Reference amplitude [plant output units], > 0 (without noise and input
        nonlinearity the loop is homogeneous: the results do not depend on it).
    dt : float, optional
        Sample time [s], > 0: required for continuous loops, else theirs.
    settle : float
        Transient skipped before the window [s], >= 0.
    settle_periods, min_periods : int
        Periods of transient (at least) and of window (at least).
    min_window : float
        Shortest window [s], >= 0.
    noise_std : float
        Measurement noise on ``y`` [plant output units], >= 0.
    seed : int, optional
        Seed of the noise: ``numpy.random.default_rng(seed).normal(0, noise_std)`` drawn
        sample after sample, run after run (loops outer, frequencies inner).
    input_nonlinearity : PrandtlIshlinskii, optional
        The actuator's hysteresis between ``u`` and the plant (:func:`resetlab.simulate`),
        each run from its virgin state; the responses then depend on ``amplitude``.

    Returns
    -------
    tuple of MeasuredResponse
        One per loop, at the coherent frequencies, increasing (targets that
        share one coherent frequency are measured once).

    Raises
    ------
    TypeError
        If ``loops`` is not a loop (a ResetLoop, DualLoop included, or a DiscreteLoop)
        or a non-empty sequence of them, a loop has a block of measured
        frequency-response data (:func:`resetlab.sim.discretise`), ``omega`` is not
        real numbers, a scalar argument is not a real number, or ``seed`` is not
        None or an integer (checked with noise or without).
    ValueError
        If ``dt`` is missing for a continuous loop or does not match a discrete
        one, the loops have different ``dt``, a frequency is not finite and > 0 or
        not below Nyquist, or another argument is out of range.
    SimulationDivergedError
        If a run diverges.

    Examples
    --------
    The toy loop of :class:`resetlab.loop.DualLoop` measured at 100 and 300 rad/s,
    beside the describing-function prediction: the measured ``|S_er|`` agrees within
    1 %; at 100 rad/s the loop resets 7.5 times per period (multiple resets):

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> (m,) = rl.measure_responses(loop, [100.0, 300.0], dt=1e-4)
    >>> m.omega.round(2).tolist()  # moved to coherent frequencies
    [100.01, 299.91]
    >>> np.abs(m.S).round(3).tolist(), np.abs(loop.sensitivity(m.omega)).round(3).tolist()
    ([0.451, 0.608], [0.447, 0.603])
    >>> m.resets_per_period.tolist()
    [7.5, 2.0]
    """
    dls, dt, wc, n_settle, n_win, m = _sine_runs(loops, omega, dt, settle, settle_periods,
                                                 min_periods, min_window)
    a = positive_scalar(amplitude, "amplitude", unit="plant output units")
    out = _run_sines(dls, wc, n_settle, n_win, m, a, dt, noise_std, seed, input_nonlinearity)
    return tuple(MeasuredResponse(wc.copy(), o[:, 0], o[:, 1], o[:, 2], o[:, 3].real,
                                  o[:, 4].real, m.copy(), dl.reset is not None)
                 for o, dl in zip(out, dls, strict=True))


def measure_resets(loop: ResetLoop | DiscreteLoop, omega: ArrayLike, *, dt: float | None = None,
                   settle: float = 0.15, settle_periods: int = 2, min_periods: int = 4,
                   min_window: float = 0.02) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Resets per period of a loop's sine responses: :func:`measure_responses`' runs, counted.

    The same runs as :func:`measure_responses` (``r = sin(omega' t)`` from rest, the
    transient, then whole periods at the coherent frequency ``omega'``), without noise or
    input nonlinearity, and only the resets in the window counted: the same
    ``resets_per_period`` without the Fourier analysis, for a screening that needs no more
    (an automatic design's).

    Parameters
    ----------
    loop : ResetLoop or DiscreteLoop
        The loop (a continuous one is discretised at ``dt``).
    omega : array_like, 1-D
        Target frequencies [rad/s], > 0, below Nyquist.
    dt : float, optional
        Sample time [s], > 0: required for a continuous loop.
    settle, settle_periods, min_periods, min_window
        As for :func:`measure_responses`.

    Returns
    -------
    (ndarray, ndarray)
        The coherent frequencies [rad/s], increasing, and the mean resets per period there.

    Raises
    ------
    TypeError, ValueError, SimulationDivergedError
        As :func:`measure_responses`.

    Examples
    --------
    The toy loop of :func:`measure_responses`: 7.5 resets per period at 100 rad/s, two at
    300 rad/s, as it measures them:

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> w, n = rl.measure_resets(loop, [100.0, 300.0], dt=1e-4)
    >>> n.tolist()
    [7.5, 2.0]
    """
    if not isinstance(loop, ResetLoop | DiscreteLoop):
        raise TypeError(f"loop must be a ResetLoop (DualLoop included) or a DiscreteLoop; got "
                        f"{describe(loop)}")
    dls, dt, wc, n_settle, n_win, m = _sine_runs(loop, omega, dt, settle, settle_periods,
                                                 min_periods, min_window)
    out = _run_sines(dls, wc, n_settle, n_win, m, 1.0, dt, 0.0, None, None, harmonics=False)
    return wc.copy(), out[0, :, 3].real.copy()


def _sine_runs(loops, omega, dt, settle, settle_periods, min_periods, min_window) -> tuple:
    """The discrete loops, ``dt``, the coherent frequencies and each run's transient, window
    (samples) and periods, checked (:func:`measure_responses`' arguments)."""
    single = isinstance(loops, ResetLoop | DiscreteLoop)
    seq = [loops] if single else list(loops) if isinstance(loops, Sequence) else None
    if not seq:
        raise TypeError(f"loops must be a ResetLoop (DualLoop included), a DiscreteLoop or a "
                        f"non-empty sequence of them; got {describe(loops)}")
    dls = [as_discrete(lp, dt, f"loops[{i}]") for i, lp in enumerate(seq)]
    dt = common_dt(dls)
    w = np.sort(as_frequencies(omega).reshape(-1))
    settle = positive_scalar(settle, "settle", unit="s", allow_zero=True)
    count(settle_periods, "settle_periods", 0)
    m = np.array([whole_periods(x, min_periods, min_window) for x in w])
    wc, n_win = coherent_window(w, m, dt)
    wc, first = np.unique(wc, return_index=True)  # targets that met on one coherent point
    m, n_win = m[first], n_win[first]
    with np.errstate(over="ignore"):
        n_settle = sample_counts(np.ceil(np.maximum(settle, settle_periods * _period(wc)) / dt),
                                 f"the samples of the transient (settle={settle!r} s)")
    return dls, dt, wc, n_settle, n_win, m


def _run_sines(dls: list[DiscreteLoop], wc: NDArray, n_settle: NDArray, n_win: NDArray,
               m: NDArray, a: float, dt: float, noise_std: float, seed: int | None,
               nonlinearity=None, harmonics: bool = True) -> NDArray:
    """Harmonics ``(R1, E1, Y1, resets/period, peak |e|)`` per (loop, frequency), batched;
    without ``harmonics`` only the resets per period (the rest 0)."""
    runs = [(i, j) for i in range(len(dls)) for j in range(wc.size)]
    lengths = np.array([n_settle[j] + n_win[j] for _, j in runs])
    source = noise_source(noise_std, seed)
    out = np.zeros((len(runs), 5), dtype=complex)
    times = {}
    for group in _batches(lengths, MAX_BATCH_SAMPLES):
        refs = []
        for g in group:
            n = int(lengths[g])
            if n not in times:
                times[n] = np.arange(n) * dt
            refs.append(a * np.sin(wc[runs[g][1]] * times[n]))
        noise = None if source is None else source[0].normal(0.0, source[1],
                                                            int(lengths[group].sum()))
        res = simulate_runs(dls, [runs[g][0] for g in group], refs, noise, nonlinearity)
        for g, rr in zip(group, res, strict=True):
            j = runs[g][1]
            if harmonics:
                out[g] = _harmonics(rr, float(wc[j]), int(m[j]))
            else:
                sl, _ = steady_window(rr.t.size, rr.dt, float(wc[j]), periods=int(m[j]))
                out[g, 3] = _resets_in_window(rr, sl, int(m[j]))
    return out.reshape(len(dls), wc.size, 5)


def merge_responses(a: MeasuredResponse, b: MeasuredResponse) -> MeasuredResponse:
    """The points of two measurements of the same loop, sorted by frequency.

    Where both hold (nearly, relative 1e-9) the same frequency, ``a``'s point is kept.

    Parameters
    ----------
    a, b : MeasuredResponse
        Two measurements of one loop (e.g. a sweep and its refinement).

    Returns
    -------
    MeasuredResponse

    Raises
    ------
    TypeError
        If ``a`` or ``b`` is not a MeasuredResponse.
    ValueError
        If one has a reset element and the other not.
    """
    for name, x in (("a", a), ("b", b)):
        if not isinstance(x, MeasuredResponse):
            raise TypeError(f"{name} must be a MeasuredResponse; got {type(x).__name__}")
    if a.has_reset != b.has_reset:
        raise ValueError("a and b must measure the same loop: one has a reset element, "
                         "the other not")
    dup = np.isclose(b.omega[:, None], a.omega[None, :], rtol=1e-9, atol=0.0).any(axis=1)
    keep = ~dup
    fields = ("omega", "R1", "E1", "Y1", "resets_per_period", "peak_error", "periods")
    cat = {f: np.concatenate([getattr(a, f), getattr(b, f)[keep]]) for f in fields}
    order = np.argsort(cat["omega"], kind="stable")
    return MeasuredResponse(**{f: v[order] for f, v in cat.items()}, has_reset=a.has_reset)


# -- characteristics of sampled responses ---------------------------------------------------
def refinement_frequencies(ch: LoopMargins, span: float = 0.02, n: int = 5
                           ) -> NDArray[np.float64]:
    """Frequencies to measure again around omega_b, the phase crossover and omega_c.

    ``n`` log-spaced points over ``[w/(1 + span), w (1 + span)]`` around each
    (finite) crossing.

    Parameters
    ----------
    ch : LoopMargins
        Characteristics of a first measurement (:meth:`MeasuredResponse.characteristics`).
    span : float
        Relative half-width around each crossing [-], > 0.
    n : int
        Points per crossing, >= 2.

    Returns
    -------
    ndarray
        Angular frequencies [rad/s], sorted.

    Raises
    ------
    TypeError
        If ``ch`` is not LoopMargins.
    ValueError
        If ``span`` is not > 0 or ``n`` is not an integer >= 2.

    Examples
    --------
    >>> from resetlab.experiment import refinement_frequencies
    >>> from resetlab.margins import LoopMargins
    >>> ch = LoopMargins(100.0, 0.5, 2.0, float("nan"))  # no phase crossover
    >>> refinement_frequencies(ch, span=0.01, n=3).round(3).tolist()
    [99.01, 100.0, 101.0]
    """
    if not isinstance(ch, LoopMargins):
        raise TypeError(f"ch must be LoopMargins; got {type(ch).__name__}")
    s = positive_scalar(span, "span", unit="-")
    n = count(n, "n", 2)
    centres = [c for c in (ch.omega_b, ch.omega_pc, ch.omega_c)
               if c is not None and np.isfinite(c)]
    return np.sort(np.concatenate([np.geomspace(c / (1 + s), c * (1 + s), n) for c in centres]))


# -- tracking ---------------------------------------------------------------------------------
def tracking_run(loop: ResetLoop | DiscreteLoop, omega: float, amplitude: float, *,
                 periods: int, settle: float = 0.2, noise_std: float = 0.0,
                 seed: int | None = None, dt: float | None = None,
                 noise: ArrayLike | Callable[[int], ArrayLike] | None = None,
                 input_nonlinearity: PrandtlIshlinskii | None = None) -> SimulationResult:
    """Simulate tracking of a symmetric triangle: ``settle`` seconds, then ``periods`` periods.

    The reference is :func:`resetlab.signals.triangle_reference` (zero mean,
    peak ``amplitude``), run from rest for ``settle + periods 2 pi/omega``
    seconds; noise and input nonlinearity as in :func:`resetlab.sim.simulate`.

    Parameters
    ----------
    loop : ResetLoop or DiscreteLoop
        The loop, a ResetLoop (DualLoop included; discretised at ``dt``) or a
        DiscreteLoop.
    omega : float
        Angular frequency of the triangle [rad/s], > 0, below Nyquist.
    amplitude : float
        Peak of the triangle [plant output units].
    periods : int
        Whole periods after the transient, >= 1.
    settle : float
        Transient before them [s], >= 0.
    noise_std : float
        Measurement noise on ``y`` [plant output units], >= 0.
    seed : int, optional
        Seed of the noise.
    dt : float, optional
        Sample time [s], > 0: required for a continuous loop, else the loop's.
    noise : array_like or callable, optional
        The measurement noise samples instead of ``noise_std``: an array of the run's
        length, or a callable ``n -> array`` of ``n`` samples (the run's length is known
        here only; e.g. ``lambda n: resetlab.noise_from_psd(spectrum, n, dt, seed=1)``).
    input_nonlinearity : PrandtlIshlinskii, optional
        The actuator's hysteresis between ``u`` and the plant.

    Returns
    -------
    SimulationResult

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop (DualLoop included) or a DiscreteLoop, a scalar
        argument is not a real number, or ``seed`` is not None or an integer.
    ValueError
        If ``dt`` is missing or does not match, or an argument is out of range.
    SimulationDivergedError
        If the run diverges.
    """
    dl = as_discrete(loop, dt, "loop")
    w = positive_scalar(omega, "omega")
    m = count(periods, "periods")
    s = positive_scalar(settle, "settle", unit="s", allow_zero=True)
    _, r = triangle_reference(w, amplitude, s + m * _period(w), dl.dt)
    if callable(noise):
        noise = noise(r.size)
    return simulate(dl, r, noise_std=noise_std, seed=seed, noise=noise,
                    input_nonlinearity=input_nonlinearity)


def tracking_rms(loop: ResetLoop | DiscreteLoop, omega: float, amplitude: float, *,
                 periods: int, settle: float = 0.2, noise_std: float = 0.0,
                 seed: int | None = None, dt: float | None = None,
                 noise: ArrayLike | Callable[[int], ArrayLike] | None = None,
                 input_nonlinearity: PrandtlIshlinskii | None = None) -> float:
    """RMS tracking error ``e = r - y_m`` over the last ``periods`` whole periods [output units].

    No delay compensation: ``e`` is the error the controller sees. The run is
    :func:`tracking_run`'s; the window :func:`resetlab.signals.steady_window`'s.

    Parameters
    ----------
    loop : ResetLoop or DiscreteLoop
        The loop, a ResetLoop (DualLoop included; discretised at ``dt``) or a
        DiscreteLoop.
    omega : float
        Angular frequency of the triangle [rad/s], > 0, below Nyquist.
    amplitude : float
        Peak of the triangle [plant output units].
    periods : int
        Whole periods after the transient, >= 1; the RMS is taken over them.
    settle : float
        Transient before them [s], >= 0.
    noise_std : float
        Measurement noise on ``y`` [plant output units], >= 0.
    seed : int, optional
        Seed of the noise.
    dt : float, optional
        Sample time [s], > 0: required for a continuous loop, else the loop's.
    noise : array_like or callable, optional
        The measurement noise samples instead of ``noise_std``: an array of the run's
        length, or a callable ``n -> array`` of ``n`` samples (the run's length is known
        here only; e.g. ``lambda n: resetlab.noise_from_psd(spectrum, n, dt, seed=1)``).
    input_nonlinearity : PrandtlIshlinskii, optional
        The actuator's hysteresis between ``u`` and the plant.

    Returns
    -------
    float
        The RMS error [plant output units].

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop (DualLoop included) or a DiscreteLoop, a scalar
        argument is not a real number, or ``seed`` is not None or an integer.
    ValueError
        If ``dt`` is missing or does not match, or an argument is out of range.
    SimulationDivergedError
        If the run diverges.

    Examples
    --------
    The toy loop of :class:`resetlab.loop.DualLoop` tracking a 20 rad/s triangle of
    unit peak:

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> round(rl.tracking_rms(loop, 20.0, 1.0, periods=2, settle=0.1, dt=1e-4), 4)
    0.0693
    """
    res = tracking_run(loop, omega, amplitude, periods=periods, settle=settle,
                       noise_std=noise_std, seed=seed, dt=dt, noise=noise,
                       input_nonlinearity=input_nonlinearity)
    return rms_over_periods(res.e, res.dt, omega, periods)
