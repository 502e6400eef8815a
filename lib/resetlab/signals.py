"""Sampled signals: references, steady-state windows, RMS, harmonics, zero crossings, and the
shares of a band on a logarithmic frequency axis.

One window rule serves every steady-state measurement of the library: the
window is the **last** whole periods of a run (:func:`steady_window`), a
whole number of periods of ``omega`` rounded to whole samples. Harmonics
(:func:`harmonic`), resets per period (:func:`mean_resets_per_period`), RMS
errors (:func:`rms_over_periods`) and the virtual experiment's measurements
all use it. Written by hand: numpy and scipy have the pieces (``np.sign``,
DFT sums) but no steady-state window or reset count.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import (
    as_frequencies,
    count,
    describe,
    finite_scalar,
    harmonic_order,
    numeric_array,
    positive_scalar,
    sample_counts,
)
from .units import hz_to_rad, rad_to_hz

__all__ = [
    "rms",
    "sign_changes",
    "count_sign_changes",
    "fourier_coefficient",
    "log_widths",
    "log_share",
    "sample_times",
    "sine_reference",
    "triangle_reference",
    "whole_periods",
    "coherent_window",
    "steady_window",
    "rms_over_periods",
    "harmonic",
    "mean_resets_per_period",
]

SIGNALS = ("r", "e", "e_s", "u", "u_r", "y")


def _finite_1d(x: ArrayLike, name: str) -> NDArray[np.float64]:
    a = numeric_array(x, name, "an array of real numbers")
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array; got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.flatnonzero(~np.isfinite(a))[0])
        raise ValueError(f"{name} must be finite; got {float(a[bad])!r} at index {bad}")
    return a


def _binary_exponent(a: NDArray[np.float64]) -> int:
    """The exponent ``e`` with ``max |a| 2^-e`` in [0.5, 1) (0 for all zeros): ``ldexp(a, -e)``
    is exact (no rounding: a change of exponent), and neither its squares nor its sums
    overflow. ``2^-e`` itself may not be a float (subnormal ``a``), so use ``np.ldexp``."""
    return math.frexp(float(np.max(np.abs(a))))[1]


def rms(x: ArrayLike) -> float:
    """Root mean square of a finite 1-D signal.

    Parameters
    ----------
    x : array_like, 1-D
        Samples [any unit], finite, at least one.

    Returns
    -------
    float
        ``sqrt(mean(x^2))`` [unit of ``x``].

    Raises
    ------
    TypeError
        If ``x`` is not real numbers (text, booleans, complex numbers, Python objects).
    ValueError
        If ``x`` is not a non-empty 1-D array of finite values.

    See Also
    --------
    rms_over_periods : the RMS over the last whole periods of a run.

    Notes
    -----
    ``x`` is scaled by a power of two that brings ``max |x|`` into [0.5, 1) before it is
    squared, and the result scaled back (as BLAS ``nrm2`` and so ``scipy.linalg.norm``
    scale to avoid the overflow of the squares): exact, the same bits as without it
    wherever the squares neither over- nor underflow, and finite and right for any
    finite ``x`` (1e200 or 5e-324 alike).

    Examples
    --------
    >>> from resetlab.signals import rms
    >>> rms([1.0, -1.0, 1.0, -1.0])
    1.0
    >>> round(rms([3e200, -4e200, 0.0, 0.0]) / 1e200, 12)  # sqrt((9 + 16)/4); x^2 overflows
    2.5
    """
    a = _finite_1d(x, "x")
    e = _binary_exponent(a)
    b = np.ldexp(a, -e)
    return float(np.ldexp(np.sqrt(np.mean(b * b)), e))


def sign_changes(x: ArrayLike) -> NDArray[np.intp]:
    """Indices ``k`` where ``x[k-1]`` and ``x[k]`` have strictly opposite signs.

    Samples that are exactly zero take the sign of the previous non-zero sample,
    so a signal touching zero and returning counts no crossing, and one that
    passes through an exact zero counts one.

    Parameters
    ----------
    x : array_like, 1-D
        Samples, finite.

    Returns
    -------
    ndarray of int
        The indices ``k``, increasing.

    Raises
    ------
    ValueError
        If ``x`` is not a non-empty 1-D array of finite values.

    Examples
    --------
    >>> from resetlab.signals import sign_changes
    >>> sign_changes([1.0, 0.0, -1.0, -2.0, 3.0]).tolist()
    [2, 4]
    """
    a = np.sign(_finite_1d(x, "x"))
    # carry the last non-zero sign forward over exact zeros
    idx = np.where(a != 0, np.arange(a.size), 0)
    np.maximum.accumulate(idx, out=idx)
    s = a[idx]
    return np.flatnonzero((s[1:] * s[:-1]) < 0) + 1


def count_sign_changes(x: ArrayLike, periodic: bool = False) -> int:
    """Number of sign changes of ``x``; with ``periodic`` the wrap-around counts too.

    Parameters
    ----------
    x : array_like, 1-D
        Samples, finite (exact zeros as in :func:`sign_changes`).
    periodic : bool
        Count the change from ``x[-1]`` back to ``x[0]`` too (``x`` one period).

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``x`` is not a non-empty 1-D array of finite values.

    Examples
    --------
    >>> from resetlab.signals import count_sign_changes
    >>> count_sign_changes([1.0, -1.0, 1.0, -1.0]), count_sign_changes([1, -1, 1, -1], True)
    (3, 4)
    """
    a = _finite_1d(x, "x")
    return int(sign_changes(np.concatenate([a, a[:1]]) if periodic else a).size)


def fourier_coefficient(x: ArrayLike, t: ArrayLike, omega: float, n: int = 1) -> complex:
    """Complex amplitude ``c`` with ``x ~ |c| sin(n omega t + angle c)`` over whole periods.

    ``t`` must be uniformly sampled and span an integer number of periods of
    ``omega`` (the caller's responsibility; the result is a DFT bin).

    Parameters
    ----------
    x, t : array_like, 1-D
        Samples [any unit] and their times [s], finite, of equal length.
    omega : float
        Fundamental [rad/s], > 0.
    n : int
        Harmonic order [-], >= 1.

    Returns
    -------
    complex
        ``c = a + j b`` where ``x ~ a sin(n omega t) + b cos(n omega t)`` [unit of ``x``].

    Raises
    ------
    TypeError
        If ``x`` or ``t`` is not real numbers (text, booleans, complex numbers,
        Python objects).
    ValueError
        If ``x`` or ``t`` is not 1-D and finite, their lengths differ, ``omega``
        is not > 0, ``n`` is not an integer >= 1, ``n omega t`` overflows, or the
        coefficient is too large for a float.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.signals import fourier_coefficient
    >>> t = np.arange(100) / 100.0
    >>> c = fourier_coefficient(2.0 * np.sin(2 * np.pi * t + 0.5), t, 2 * np.pi)
    >>> round(abs(c), 12), round(float(np.angle(c)), 12)
    (2.0, 0.5)
    """
    x = _finite_1d(x, "x")
    t = _finite_1d(t, "t")
    if x.shape != t.shape:
        raise ValueError(f"x and t must have the same length; got {x.size} and {t.size}")
    w = positive_scalar(omega, "omega")
    n = harmonic_order(n)
    with np.errstate(over="ignore"):
        phase = n * w * t
    if not np.all(np.isfinite(phase)):
        raise ValueError(f"n * omega * t overflows (n={n}, omega={w!r} rad/s, max |t| = "
                         f"{float(np.max(np.abs(t)))!r} s): the phase must be finite")
    # x = a sin + b cos  ->  c = a + j b  gives |c| sin(wt + angle c); x scaled by a power
    # of two (exact) so that the sums do not overflow for huge finite x
    e = _binary_exponent(x)
    xs = np.ldexp(x, -e)
    with np.errstate(over="ignore"):
        a = float(np.ldexp(2.0 * np.mean(xs * np.sin(phase)), e))
        b = float(np.ldexp(2.0 * np.mean(xs * np.cos(phase)), e))
    c = complex(a, b)
    if not (math.isfinite(c.real) and math.isfinite(c.imag)):
        raise ValueError(f"the Fourier coefficient of x (max |x| = {float(np.max(np.abs(x)))!r}) "
                         "is too large for a float")
    return c


# -- references -------------------------------------------------------------------------------
def log_widths(f: ArrayLike) -> NDArray[np.float64]:
    """The weight of each point of an increasing grid on a logarithmic frequency axis.

    Each point stands for the half-way interval to its neighbours in ``log f`` (the end
    points for half of one), so that a grid dense in one part does not weigh that part
    more; the weights sum to ``log(f[-1] / f[0])`` (one point: weight 1).

    Parameters
    ----------
    f : array_like
        Increasing frequencies [any unit], > 0.

    Returns
    -------
    ndarray
        The weights, one per point.

    Raises
    ------
    TypeError
        If ``f`` is not real numbers (text, booleans, complex numbers, Python objects).
    ValueError
        If ``f`` is empty, not finite and > 0 (and within
        :data:`resetlab._validate.FREQUENCY_RANGE`), or not increasing.

    Examples
    --------
    >>> from resetlab.signals import log_widths
    >>> log_widths([1.0, 10.0, 100.0]) / np.log(10.0)
    array([0.5, 1. , 0.5])
    """
    x = np.log(as_frequencies(f, "f").reshape(-1))
    if np.any(np.diff(x) <= 0):
        raise ValueError(f"f must be a non-empty increasing grid; got {describe(f)}")
    if x.size == 1:
        return np.ones(1)
    edges = np.concatenate([x[:1], 0.5 * (x[1:] + x[:-1]), x[-1:]])
    return np.diff(edges)


def log_share(mask: ArrayLike, f: ArrayLike) -> float:
    """The share of the band spanned by the grid ``f`` where ``mask`` holds, on a log axis.

    Each point weighs its :func:`log_widths` share of the band.

    Parameters
    ----------
    mask : array_like of bool
        Where the property holds, one per point of ``f``.
    f : array_like
        Increasing frequencies [any unit], > 0.

    Returns
    -------
    float
        In [0, 1].

    Raises
    ------
    TypeError
        If ``mask`` is not booleans (numbers and text are not read as truth values),
        or ``f`` is not real numbers.
    ValueError
        If ``mask`` and ``f`` differ in size, or ``f`` is not a valid grid.

    Examples
    --------
    >>> from resetlab.signals import log_share
    >>> log_share([True, True, False], [1.0, 10.0, 100.0])
    0.75
    """
    try:
        m = np.asarray(mask)
    except (TypeError, ValueError):  # a ragged nesting
        m = np.asarray(None)
    if m.dtype.kind != "b":
        raise TypeError(f"mask must be booleans (e.g. x > 0); got {describe(mask)} of dtype "
                        f"{m.dtype}")
    m = m.reshape(-1)
    width = log_widths(f)
    if m.size != width.size:
        raise ValueError(f"mask must hold one value per frequency ({width.size}); got {m.size}")
    if m.size == 1:
        return float(m[0])
    return float(width[m].sum() / width.sum())


def sample_times(duration: float, dt: float) -> NDArray[np.float64]:
    """Sample times ``t = k dt`` for ``k < round(duration/dt)`` [s].

    Parameters
    ----------
    duration : float
        Length [s], > 0.
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    ndarray
        ``t`` [s], at least 2 samples.

    Raises
    ------
    TypeError
        If ``duration`` or ``dt`` is not a real number.
    ValueError
        If ``duration`` or ``dt`` is not > 0, or ``duration`` holds fewer than 2 samples
        or more than 2**53.
    """
    duration = positive_scalar(duration, "duration", unit="s")
    dt = positive_scalar(dt, "dt", unit="s")
    with np.errstate(over="ignore"):
        ratio = duration / dt
    n = int(sample_counts(ratio, f"the samples in duration/dt = {duration!r}/{dt!r}"))
    if n < 2:
        raise ValueError(f"duration={duration!r} s holds fewer than 2 samples of dt={dt!r} s")
    return np.arange(n) * dt


def _below_nyquist(omega: float, dt: float, name: str = "omega") -> float:
    w = positive_scalar(omega, name)
    dt = positive_scalar(dt, "dt", unit="s")
    if rad_to_hz(w) >= 0.5 / dt:
        raise ValueError(f"{name}={w!r} rad/s ({rad_to_hz(w):.6g} Hz) must be below the Nyquist "
                         f"frequency {0.5 / dt:.6g} Hz of dt={dt!r} s")
    return w


def sine_reference(omega: float, amplitude: float, duration: float, dt: float,
                   *, phase: float = 0.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``r = amplitude sin(omega t + phase)`` sampled at ``t = k dt``, ``k < duration/dt``.

    Parameters
    ----------
    omega : float
        Angular frequency [rad/s], > 0 and below the Nyquist frequency ``pi/dt``.
    amplitude : float
        Peak value [plant output units], finite.
    duration : float
        Length [s] (rounded to whole samples), > 0.
    dt : float
        Sample time [s], > 0.
    phase : float
        Phase [rad].

    Returns
    -------
    t : ndarray
        Sample times [s].
    r : ndarray
        The reference [plant output units].

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``omega``, ``duration`` or ``dt`` is not > 0, the duration holds fewer
        than 2 samples, or ``omega`` is at or above the Nyquist frequency (the
        samples would alias).

    Examples
    --------
    >>> from resetlab import sine_reference
    >>> from resetlab.units import hz_to_rad
    >>> t, r = sine_reference(hz_to_rad(10.0), 1.0, 0.1, 1e-3)
    >>> t.size, round(float(r.max()), 3)
    (100, 1.0)
    """
    w = _below_nyquist(omega, dt)
    a = finite_scalar(amplitude, "amplitude")
    p = finite_scalar(phase, "phase")
    t = sample_times(duration, dt)
    return t, a * np.sin(w * t + p)


def triangle_reference(omega: float, amplitude: float, duration: float, dt: float
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Symmetric zero-mean triangle of peak ``amplitude`` and angular frequency ``omega``.

    In phase with ``sin(omega t)``: 0 at ``t = 0`` and rising, peak at a
    quarter period.

    Parameters
    ----------
    omega : float
        Angular frequency [rad/s], > 0 and below the Nyquist frequency ``pi/dt``.
    amplitude : float
        Peak value [plant output units], finite.
    duration : float
        Length [s] (rounded to whole samples), > 0.
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    t : ndarray
        Sample times [s].
    r : ndarray
        The reference [plant output units].

    Raises
    ------
    TypeError, ValueError
        As :func:`sine_reference`.

    Examples
    --------
    >>> from resetlab.signals import triangle_reference
    >>> from resetlab.units import hz_to_rad
    >>> t, r = triangle_reference(hz_to_rad(1.0), 1.0, 1.0, 0.01)
    >>> r[:3].round(12).tolist(), float(r[25]), float(r[75])
    ([0.0, 0.04, 0.08], 1.0, -1.0)
    """
    f = rad_to_hz(_below_nyquist(omega, dt))
    a = finite_scalar(amplitude, "amplitude")
    t = sample_times(duration, dt)
    p = np.mod(f * t + 0.25, 1.0)  # period fraction, shifted so that r(0) = 0
    return t, a * (1.0 - 4.0 * np.abs(p - 0.5))


# -- windows ----------------------------------------------------------------------------------
def whole_periods(omega: float, min_periods: int = 1, min_time: float = 0.0) -> int:
    """Smallest whole number of periods of ``omega`` that is >= ``min_periods`` and long enough.

    Long enough: the periods span at least ``min_time`` [s].

    Parameters
    ----------
    omega : float
        Angular frequency [rad/s], > 0.
    min_periods : int
        At least this many periods, >= 1.
    min_time : float
        At least this long [s], >= 0.

    Returns
    -------
    int

    Raises
    ------
    TypeError
        If ``omega`` or ``min_time`` is not a real number.
    ValueError
        If ``omega`` is not > 0, ``min_periods`` is not an integer >= 1, ``min_time < 0``,
        or the periods in ``min_time`` are more than 2**53.

    Examples
    --------
    >>> from resetlab.signals import whole_periods
    >>> from resetlab.units import hz_to_rad
    >>> whole_periods(hz_to_rad(50.0), min_periods=4, min_time=0.1)  # 0.1 s of 50 Hz
    5
    """
    f = rad_to_hz(positive_scalar(omega, "omega"))
    t = positive_scalar(min_time, "min_time", unit="s", allow_zero=True)
    with np.errstate(over="ignore"):
        need = np.ceil(t * f - 1e-9)
    return max(count(min_periods, "min_periods"),
               int(sample_counts(need, f"the periods in min_time = {t!r} s at {f!r} Hz")))


def coherent_window(omega: ArrayLike, periods: ArrayLike, dt: float
                    ) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """Frequencies moved so that ``periods`` whole periods span a whole number of samples.

    ``N = round(periods 2 pi/(omega dt))`` samples and ``omega' = periods 2 pi/(N dt)``:
    over the window of ``N`` samples the DFT bin of ``omega'`` (and of its
    harmonics) is exact, so the measured harmonic has no leakage. The shift is
    at most half a bin, ``|omega'/omega - 1| <= 1/(2N)``.

    Parameters
    ----------
    omega : array_like
        Target angular frequencies [rad/s], > 0, below the Nyquist frequency.
    periods : array_like of int
        Whole periods per window (broadcast against ``omega``), >= 1.
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    omega_coherent : ndarray
        The coherent frequencies ``omega'`` [rad/s].
    samples : ndarray of int
        Window length ``N`` in samples.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers or ``dt`` not a real number.
    ValueError
        If ``omega`` is not finite and > 0 or not below the Nyquist frequency,
        ``periods`` are not integers >= 1, ``dt`` is not > 0, or a window would hold
        more than 2**53 samples.

    Examples
    --------
    >>> from resetlab.signals import coherent_window
    >>> w, n = coherent_window([100.0], [4], 1e-4)
    >>> w.round(6).tolist(), n.tolist()
    ([100.010908], [2513])
    """
    w = as_frequencies(omega)
    dt = positive_scalar(dt, "dt", unit="s")
    m = np.asarray(periods)
    if m.dtype.kind not in "iu" or np.any(m < 1):
        raise ValueError(f"periods must be integers >= 1; got {describe(periods)}")
    w, m = np.broadcast_arrays(w, m)
    above = rad_to_hz(w) >= 0.5 / dt
    if np.any(above):
        raise ValueError(f"omega must be below the Nyquist frequency {0.5 / dt:.6g} Hz of "
                         f"dt={dt!r} s; got {float(rad_to_hz(w[above].flat[0])):.6g} Hz")
    with np.errstate(over="ignore"):
        n = sample_counts(m * 2.0 * np.pi / (w * dt), "the samples of a window")
    return hz_to_rad(m / (n * dt)), n


def steady_window(n_samples: int, dt: float, omega: float, *, periods: int | None = None,
                  settle_periods: float = 0.0) -> tuple[slice, int]:
    """The steady-state window of a run: its last whole periods of ``omega``.

    The window ends at the last sample and holds ``periods`` whole periods
    (rounded to whole samples); with ``periods=None``, as many whole periods as
    fit after the first ``settle_periods`` periods.

    Parameters
    ----------
    n_samples : int
        Samples in the run, >= 2.
    dt : float
        Sample time [s], > 0.
    omega : float
        Fundamental [rad/s], > 0.
    periods : int, optional
        Whole periods in the window, >= 1.
    settle_periods : float
        Periods at the start that the window must not reach into, >= 0.

    Returns
    -------
    window : slice
        The samples of the window.
    periods : int
        Whole periods in it.

    Raises
    ------
    TypeError
        If ``dt``, ``omega`` or ``settle_periods`` is not a real number.
    ValueError
        If an argument is out of range, or the run does not hold the window after
        ``settle_periods``.

    Examples
    --------
    1000 samples of 1 ms at 10 Hz, after 5 periods of transient:

    >>> from resetlab.signals import steady_window
    >>> from resetlab.units import hz_to_rad
    >>> steady_window(1000, 1e-3, hz_to_rad(10.0), settle_periods=5)
    (slice(500, 1000, None), 5)
    """
    n = count(n_samples, "n_samples", 2)
    dt = positive_scalar(dt, "dt", unit="s")
    period = 2.0 * np.pi / positive_scalar(omega, "omega")
    settle = finite_scalar(settle_periods, "settle_periods")
    if settle < 0:
        raise ValueError(f"settle_periods must be >= 0; got {settle!r}")
    with np.errstate(over="ignore"):
        k0 = int(sample_counts(np.ceil(settle * period / dt - 1e-9),
                               f"the samples in settle_periods={settle!r}"))
    if periods is None:
        periods = int(np.floor((n - k0) * dt / period + 1e-9))
        if periods < 1:
            raise ValueError(f"the run ({n * dt:.6g} s) holds no whole period of {period:.6g} s "
                             f"after settle_periods={settle!r}; simulate longer")
    periods = count(periods, "periods")
    with np.errstate(over="ignore"):
        n_win = int(sample_counts(periods * period / dt, f"the samples in {periods} period(s)"))
    if n_win < 2 or n_win > n - k0:
        raise ValueError(f"{periods} period(s) of {1.0 / period:.6g} Hz are {n_win} samples of "
                         f"dt={dt!r} s; the run holds {n - k0} after settle_periods={settle!r} "
                         "(need 2 <= window <= that)")
    return slice(n - n_win, n), periods


def rms_over_periods(x: ArrayLike, dt: float, omega: float, periods: int) -> float:
    """RMS of the last ``periods`` whole periods of ``omega`` in the samples ``x``.

    The window is :func:`steady_window`'s.

    Parameters
    ----------
    x : array_like, 1-D
        Samples [any unit], finite.
    dt : float
        Sample time [s], > 0.
    omega : float
        Fundamental [rad/s], > 0.
    periods : int
        Whole periods in the window, >= 1.

    Returns
    -------
    float
        The RMS [unit of ``x``].

    Raises
    ------
    ValueError
        If ``x`` is not 1-D and finite, or the run does not hold the window.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.signals import rms_over_periods
    >>> from resetlab.units import hz_to_rad
    >>> x = np.sin(hz_to_rad(10.0) * np.arange(1000) * 1e-3)
    >>> round(rms_over_periods(x, 1e-3, hz_to_rad(10.0), periods=4), 12)  # 1/sqrt(2)
    0.707106781187
    """
    a = _finite_1d(x, "x")
    window, _ = steady_window(a.size, dt, omega, periods=periods)
    return rms(a[window])


def _result(result: object) -> object:
    if not all(hasattr(result, a) for a in ("t", "dt", "reset_indices", "has_reset")):
        raise TypeError(f"result must be a SimulationResult; got {type(result).__name__}")
    return result


def harmonic(result: object, omega: float, n: int = 1, signal: str = "e",
             settle_periods: float = 5) -> complex:
    """Steady-state ``n``-th harmonic ``c`` of a signal, ``x ~ |c| sin(n omega t + angle c)``.

    Computed by :func:`fourier_coefficient` over :func:`steady_window` (the
    whole periods after ``settle_periods``, ending at the last sample). A
    simulated sensitivity is ``harmonic(res, w, signal='e') / harmonic(res, w, signal='r')``.

    Parameters
    ----------
    result : SimulationResult
        A run of :func:`resetlab.sim.simulate` (or its relatives).
    omega : float
        Fundamental angular frequency [rad/s], > 0, below the Nyquist frequency.
    n : int
        Harmonic order [-], >= 1; ``n omega`` must be below the Nyquist frequency.
    signal : {'r', 'e', 'e_s', 'u', 'u_r', 'y'}
        The signal of ``result`` to analyse.
    settle_periods : float
        Periods skipped at the start, >= 0.

    Returns
    -------
    complex
        ``c`` [unit of the signal].

    Raises
    ------
    TypeError
        If ``result`` is not a SimulationResult.
    ValueError
        If ``signal`` is unknown, ``n`` is not an integer >= 1, ``n omega`` is not
        below the Nyquist frequency, or the run holds no whole period after
        ``settle_periods``.

    Examples
    --------
    The first and third harmonics of a sampled Clegg integrator driven by a 10 Hz
    sine match its HOSIDF, ``|H_1| omega = sqrt(1 + 16/pi^2) = 1.619`` at -38.15 deg
    and ``|H_3| = 4/(3 pi omega)``:

    >>> import numpy as np
    >>> from resetlab import clegg, harmonic, simulate_reset_element, sine_reference
    >>> from resetlab.units import hz_to_rad
    >>> w = float(hz_to_rad(10.0))
    >>> t, e = sine_reference(w, 1.0, 1.0, 1e-4)
    >>> res = simulate_reset_element(clegg(), e, 1e-4)
    >>> c1 = harmonic(res, w, 1, signal="u_r")
    >>> round(abs(c1) * w, 3), round(float(np.rad2deg(np.angle(c1))), 2)
    (1.619, -38.15)
    >>> round(abs(harmonic(res, w, 3, signal="u_r")) * 3 * np.pi * w / 4, 3)
    1.0
    """
    res = _result(result)
    if signal not in SIGNALS:
        raise ValueError(f"signal must be one of {', '.join(map(repr, SIGNALS))}; "
                         f"got {describe(signal)}")
    n = harmonic_order(n)
    w = positive_scalar(omega, "omega")
    _below_nyquist(n * w, res.dt, "n * omega")
    window, _ = steady_window(res.t.size, res.dt, w, settle_periods=settle_periods)
    x = getattr(res, signal)[window]
    return fourier_coefficient(x, res.t[window], w, n)


def mean_resets_per_period(result: object, omega: float, settle_periods: float = 5) -> float:
    """Mean number of resets per period of ``omega`` in steady state.

    Counts the reset instants in :func:`steady_window` after ``settle_periods``
    periods. Two is the HOSIDF assumption; more is the multiple-reset behaviour.

    Parameters
    ----------
    result : SimulationResult
        A run of :func:`resetlab.sim.simulate` (or its relatives).
    omega : float
        Fundamental angular frequency [rad/s], > 0.
    settle_periods : float
        Periods skipped at the start, >= 0.

    Returns
    -------
    float
        Resets per period [-].

    Raises
    ------
    TypeError
        If ``result`` is not a SimulationResult.
    ValueError
        For the result of a linear loop (``reset=None``), which has no resets, or a
        run that holds no whole period after ``settle_periods``.

    Examples
    --------
    A Clegg integrator driven by a sine resets at each zero crossing of its input:

    >>> from resetlab import clegg, mean_resets_per_period, simulate_reset_element
    >>> from resetlab import sine_reference
    >>> from resetlab.units import hz_to_rad
    >>> w = float(hz_to_rad(10.0))
    >>> t, e = sine_reference(w, 1.0, 1.0, 1e-4)
    >>> mean_resets_per_period(simulate_reset_element(clegg(), e, 1e-4), w)
    2.0
    """
    res = _result(result)
    if not res.has_reset:
        raise ValueError("result comes from a linear loop (reset=None): it has no reset "
                         "element, so reset statistics are undefined")
    window, periods = steady_window(res.t.size, res.dt, omega, settle_periods=settle_periods)
    idx = res.reset_indices
    return float(np.count_nonzero((idx >= window.start) & (idx < window.stop)) / periods)
