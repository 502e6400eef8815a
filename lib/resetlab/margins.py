"""Crossover, stability margins and closed-loop bandwidth: one implementation.

The paper's characteristics (Table VI): ``omega_b``, the first 0 dB crossing
of ``|L|``; the phase margin ``PM = pi + angle L(j omega_b)`` wrapped into
``(-pi, pi]`` (as python-control's ``stability_margins``); the gain margin,
the smallest ``1/|L|`` at a phase crossover (the unwrapped phase of ``L``
passing an odd multiple of ``pi``) above ``omega_b``; and ``omega_c``, the
first frequency where ``|T|`` leaves the ``+-band_db`` dB band.

:func:`loop_margins` locates every crossing on a sampled grid. Between two
samples it either interpolates (magnitude in dB and unwrapped phase linear
in ``log omega``: the route for measured responses) or, when the responses
are given as callables, refines the bracketed crossing with Brent's method
(the route for models; a loop's crossover and phase crossovers side by side,
one evaluation of the loop per step for all: :mod:`resetlab._brent`).
:func:`max_admissible_gain` applies the same definitions to ``c L`` for many
gains ``c`` at once (the tuning's inner loop). python-control's
``stability_margins`` is not used as the primary route because it takes no
callable with a pure delay or reset harmonics and reports the margins of
every crossing rather than these definitions; the tests hold this module
against it on rational loops.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from ._brent import brentq_many
from ._validate import as_frequencies, finite_scalar, numeric_array, positive_scalar
from .signals import sign_changes
from .units import db_to_mag, mag_to_db

__all__ = ["LoopMargins", "loop_margins", "bandwidth", "crossover", "phase_crossovers",
           "first_crossing", "max_admissible_gain", "max_gain_with_s_peak"]

Response = Callable[[NDArray[np.float64]], NDArray[np.complex128]]


@dataclass(frozen=True)
class LoopMargins:
    """Crossover, margins and (optionally) closed-loop bandwidth of a loop.

    Returned by :func:`loop_margins` (and :meth:`resetlab.loop.DualLoop.margins`).

    Attributes
    ----------
    omega_b : float
        First 0 dB crossing of ``|L|`` [rad/s].
    phase_margin : float
        ``pi + angle L(j omega_b)`` wrapped into ``(-pi, pi]`` [rad].
    gain_margin : float
        Smallest ``1/|L|`` at a phase crossover above ``omega_b`` [ratio];
        ``inf`` if there is none on the grid.
    omega_pc : float
        That phase crossover [rad/s]; ``nan`` if there is none on the grid.
    omega_c : float or None
        First frequency where ``|T|`` leaves the ``+-band_db`` band [rad/s];
        None when no closed loop was given.
    """

    omega_b: float
    phase_margin: float
    gain_margin: float
    omega_pc: float
    omega_c: float | None = None


def _grid(omega: ArrayLike) -> NDArray[np.float64]:
    w = as_frequencies(omega).reshape(-1)
    if w.size < 2 or np.any(np.diff(w) <= 0):
        raise ValueError("omega must be a strictly increasing grid of at least 2 frequencies")
    return w


def _samples(w: NDArray, values: ArrayLike | Response, name: str) -> NDArray[np.complex128]:
    v = values(w) if callable(values) else values
    out = numeric_array(v, name, "complex numbers (a response on omega)",
                        complex_ok=True).reshape(-1)
    if out.shape != w.shape:
        raise ValueError(f"{name} must have omega's {w.size} points; got {out.size}")
    if not np.all(np.isfinite(out)) or np.any(out == 0):
        raise ValueError(f"{name} must be finite and non-zero on the grid")
    return out


def first_crossing(f: Callable[[NDArray], NDArray], grid: NDArray, level: float = 0.0,
                   start: float | None = None) -> float | None:
    """First ``x`` on ``grid`` (above ``start``) where ``f(x) - level`` changes sign, refined.

    ``f`` must be vectorised and continuous; the bracket found on the grid is
    refined with Brent's method.

    Parameters
    ----------
    f : callable
        Vectorised function ``ndarray -> ndarray`` of real values.
    grid : ndarray
        Increasing sample points of ``f``'s argument (e.g. frequencies [rad/s]).
    level : float
        The level to cross (in ``f``'s unit).
    start : float, optional
        Only grid points above ``start`` are searched.

    Returns
    -------
    float or None
        The crossing, or None if no crossing is on the grid.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.margins import first_crossing
    >>> round(first_crossing(np.cos, np.linspace(0.0, 10.0, 11)), 12)  # pi/2
    1.570796326795
    """
    g = np.asarray(grid, dtype=float)
    if start is not None:
        g = g[g > start]
    if g.size < 2:
        return None
    k = sign_changes(f(g) - level)
    return None if k.size == 0 else _refine(f, g, int(k[0]), level)


#: Brent's tolerances on a bracket ``[w[k-1], w[k]]`` of the grid: ``xtol`` relative to
#: ``w[k]``, and ``rtol``. One pair for every refinement, so that the side-by-side route of
#: :func:`loop_margins` finds the roots :func:`crossover` and :func:`first_crossing` find.
_XTOL_REL, _RTOL = 1e-12, 1e-14


def _refine(f: Callable, w: NDArray, k: int, level: float) -> float:
    """Root of ``f - level`` in ``[w[k-1], w[k]]`` by Brent's method."""
    return float(brentq(lambda x: float(f(np.array([x]))[0] - level), w[k - 1], w[k],
                        xtol=_XTOL_REL * w[k], rtol=_RTOL))


def _no_crossover(w: NDArray) -> ValueError:
    return ValueError(f"|L| does not cross 0 dB on omega in [{w[0]:.4g}, {w[-1]:.4g}] "
                      "rad/s; widen the grid")


def _interp(x: NDArray, v: NDArray, k: int, level: float) -> float:
    """Linear crossing of ``level`` by ``v`` between samples ``k-1`` and ``k`` of ``x``."""
    return float(x[k - 1] + (x[k] - x[k - 1]) * (level - v[k - 1]) / (v[k] - v[k - 1]))


def _first_level(w: NDArray, v: NDArray, level: float, exact: Callable | None,
                 after: float = -np.inf) -> float | None:
    """First ``omega > after`` where ``v`` (a function of ``log omega`` on the grid) crosses
    ``level``: interpolated, or refined on ``exact``."""
    x = np.log(w)
    for k in sign_changes(v - level):
        at = (np.exp(_interp(x, v, int(k), level)) if exact is None
              else _refine(exact, w, int(k), level))
        if at > after:
            return float(at)
    return None


def phase_crossovers(x: NDArray, ph: NDArray, after: float) -> list[float]:
    """Every ``x`` above ``after`` where the unwrapped phase passes an odd multiple of pi.

    ``x`` is the grid's variable (``log omega`` for the sampled routes) and
    ``ph`` the unwrapped phase on it; crossings are interpolated linearly.

    Parameters
    ----------
    x : ndarray
        Increasing grid variable, e.g. ``log omega`` [log rad/s].
    ph : ndarray
        Unwrapped phase on ``x`` [rad].
    after : float
        Only crossings above ``after`` (in ``x``'s unit) are returned.

    Returns
    -------
    list of float
        The crossings, in ``x``'s unit, increasing.
    """
    return [x0 for x0, _ in _phase_brackets(x, ph) if x0 > after]


def _phase_brackets(x: NDArray, ph: NDArray) -> list[tuple[float, int]]:
    q = np.floor((ph + np.pi) / (2.0 * np.pi))  # changes where ph passes -pi + 2 pi k
    out = []
    for k in np.flatnonzero(np.diff(q) != 0) + 1:
        level = (2.0 * max(q[k - 1], q[k]) - 1.0) * np.pi
        out.append((_interp(x, ph, int(k), level), int(k)))
    return out


def crossover(omega: ArrayLike, L: ArrayLike | Response) -> float:
    """First 0 dB crossing ``omega_b`` of ``|L|`` [rad/s] (see :func:`loop_margins`).

    Parameters
    ----------
    omega : array_like, 1-D
        Strictly increasing frequencies [rad/s], > 0.
    L : array_like or callable
        The open loop on ``omega``, or a vectorised function ``omega -> L(j omega)``
        (the crossing is then refined with Brent's method).

    Returns
    -------
    float
        ``omega_b`` [rad/s].

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers, or ``L`` not complex or real numbers (text,
        booleans and Python objects are refused).
    ValueError
        If the grid is not strictly increasing, ``L`` is not finite and non-zero
        on it, or ``|L|`` does not cross 0 dB on the grid.
    """
    w = _grid(omega)
    lv = _samples(w, L, "L")
    exact = (lambda v: np.log(np.abs(L(v)))) if callable(L) else None  # noqa: E731
    wb = _first_level(w, np.log(np.abs(lv)), 0.0, exact)
    if wb is None:
        raise _no_crossover(w)
    return wb


def loop_margins(omega: ArrayLike, L: ArrayLike | Response, T: ArrayLike | Response | None = None,
                 *, band_db: float = 3.0) -> LoopMargins:
    """omega_b, PM, GM (and omega_c) of an open loop ``L`` and a closed loop ``T``.

    Parameters
    ----------
    omega : array_like, 1-D
        Strictly increasing frequencies [rad/s], > 0, bracketing the crossings and
        dense enough that the phase of ``L`` changes by less than pi between neighbours.
    L : array_like or callable
        The open loop on ``omega``, or a vectorised function ``omega -> L(j omega)``;
        a function refines every crossing with Brent's method.
    T : array_like or callable, optional
        The closed loop, likewise; gives ``omega_c``.
    band_db : float
        Half-width of the closed-loop band [dB], > 0.

    Returns
    -------
    LoopMargins
        ``omega_b``, ``phase_margin``, ``gain_margin``, ``omega_pc`` and (with ``T``)
        ``omega_c``.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers, or ``L`` or ``T`` not complex or real numbers (text,
        booleans and Python objects are refused).
    ValueError
        If the grid is not strictly increasing, does not hold the 0 dB crossing
        of ``|L|``, ``L`` or ``T`` is not finite and non-zero on it, or ``|T|``
        starts outside the band or never leaves it.

    Notes
    -----
    The characteristics of the paper's Table VI.

    Examples
    --------
    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.margins import loop_margins
    >>> L = ct.tf([1.0], [1.0, 1.0, 0.0])  # 1/(s(s+1))
    >>> m = loop_margins(np.geomspace(0.01, 100, 500), lambda w: L(1j * w))
    >>> round(m.omega_b, 4), round(float(np.rad2deg(m.phase_margin)), 2)
    (0.7862, 51.83)
    """
    w = _grid(omega)
    lv = _samples(w, L, "L")
    ph = np.unwrap(np.angle(lv))
    x = np.log(w)
    brackets = _phase_brackets(x, ph)
    if callable(L):
        wb, pm, crossings = _refined_crossings(w, L, lv, [k for _, k in brackets])
    else:
        wb = crossover(w, lv)
        pm = _wrap(np.pi + float(np.interp(np.log(wb), x, ph)))
        mag_db = mag_to_db(lv)
        crossings = [(float(np.exp(x0)), float(db_to_mag(-np.interp(x0, x, mag_db))))
                     for x0, _ in brackets]
    wpc, gm = np.nan, np.inf
    for at, g in crossings:
        if at > wb and g < gm:
            wpc, gm = at, g
    wc = None if T is None else bandwidth(w, T, band_db)
    return LoopMargins(float(wb), float(pm), float(gm), float(wpc), wc)


def _refined_crossings(w: NDArray, L: Response, lv: NDArray, phase_ks: list[int]
                       ) -> tuple[float, float, list[tuple[float, float]]]:
    """``omega_b``, the phase margin and every phase crossover ``(omega, 1/|L|)`` of the
    callable ``L``, each bracketed on the grid (``lv = L(w)``) and refined by Brent's method.

    The brackets are refined side by side (:func:`resetlab._brent.brentq_many`): each step
    evaluates ``L`` once at every bracket's point, and each root is the one
    ``scipy.optimize.brentq`` finds on that bracket alone.
    """
    k0 = sign_changes(np.log(np.abs(lv)))
    if k0.size == 0:
        raise _no_crossover(w)
    ks = [int(k0[0]), *phase_ks]  # bracket 0: log|L| = 0; the others: Im L = 0
    seen: dict[tuple[int, float], complex] = {}  # L at each bracket's points: a root is one

    def f(v: NDArray, which: NDArray) -> NDArray:
        lw = L(v)
        seen.update(zip(zip(which.tolist(), v.tolist(), strict=True), lw.tolist(), strict=True))
        return np.where(which == 0, np.log(np.abs(lw)), np.sin(np.angle(lw)))

    roots = brentq_many(f, [w[k - 1] for k in ks], [w[k] for k in ks],
                        [_XTOL_REL * w[k] for k in ks], rtol=_RTOL)
    at_roots = [complex(seen[i, r]) for i, r in enumerate(roots)]
    pm = float(np.angle(-at_roots[0]))
    return roots[0], pm, [(r, 1.0 / abs(lr)) for r, lr in zip(roots[1:], at_roots[1:],
                                                              strict=True)]


def _wrap(angle: float) -> float:
    """``angle`` wrapped into ``(-pi, pi]`` [rad]."""
    return float(_wrapped(angle))


def _wrapped(angle: ArrayLike) -> NDArray[np.float64]:
    """Each angle of ``angle`` wrapped into ``(-pi, pi]`` [rad]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


def bandwidth(omega: ArrayLike, T: ArrayLike | Response, band_db: float = 3.0) -> float:
    """Closed-loop bandwidth ``omega_c``: where ``|T|`` first leaves +-``band_db`` dB [rad/s].

    Scanning up ``omega`` (increasing, starting where ``|T|`` is inside the
    band), the first frequency where ``|T|`` drops below ``-band_db`` or rises
    above ``+band_db``. ``T`` is sampled on ``omega`` or a vectorised function
    (crossings refined with Brent's method).

    Parameters
    ----------
    omega : array_like, 1-D
        Strictly increasing frequencies [rad/s], > 0, starting inside the band.
    T : array_like or callable
        The closed loop on ``omega``, or a vectorised function ``omega -> T(j omega)``.
    band_db : float
        Half-width of the band [dB], > 0.

    Returns
    -------
    float
        ``omega_c`` [rad/s].

    Raises
    ------
    TypeError
        If ``band_db`` is not a real number, ``omega`` is not real numbers, or ``T``
        not complex or real numbers (text, booleans and Python objects are refused).
    ValueError
        If the grid is not strictly increasing, ``T`` is not finite and non-zero on
        it, ``band_db`` is not > 0, or ``|T|`` starts outside the band or never
        leaves it.

    Examples
    --------
    The -3 dB bandwidth of ``1/(s + 1)`` is ``sqrt(10^0.3 - 1) = 0.9976`` rad/s:

    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.margins import bandwidth
    >>> T = ct.tf([1.0], [1.0, 1.0])
    >>> round(bandwidth(np.geomspace(0.01, 100.0, 500), lambda w: T(1j * w)), 6)
    0.997628
    """
    w = _grid(omega)
    band = positive_scalar(band_db, "band_db", unit="dB")
    tv = mag_to_db(_samples(w, T, "T"))
    if abs(tv[0]) >= band:
        raise ValueError(f"|T| is outside +-{band:g} dB at omega[0]={w[0]!r}; start the grid "
                         "lower")
    exact = (lambda v: mag_to_db(T(v))) if callable(T) else None  # noqa: E731
    found = [c for c in (_first_level(w, tv, -band, exact), _first_level(w, tv, band, exact))
             if c is not None]
    if not found:
        raise ValueError(f"|T| stays within +-{band:g} dB on the whole grid; widen it")
    return float(min(found))


#: Samples of ``log|c L|`` that :func:`max_admissible_gain` holds at once (gains times grid).
_SCAN_ELEMENTS = 100_000


def max_admissible_gain(omega: NDArray, L: NDArray, pm_min: float, gm_min: float,
                        c_max: float = 100.0) -> float:
    """Largest factor ``c`` such that ``c L`` keeps ``PM >= pm_min`` [rad] and ``GM >= gm_min``.

    The loop must also cross 0 dB once only (``|c L| < 1`` above ``omega_b``): with
    a second crossover near a mode the margins no longer describe stability.

    ``L`` is the open loop sampled on the increasing grid ``omega`` [rad/s]. The
    margins of ``c L`` follow the sampled definitions of :func:`loop_margins`
    (log|L| and the unwrapped phase linear in log-frequency), evaluated for many
    ``c`` from one pass over ``L``: scaling moves only the level at which
    ``log|L|`` is cut. ``c`` is the largest admissible gain of a 12 %-step scan
    of ``[1/c_max, c_max]``, refined by bisection towards the next, inadmissible
    one.

    Parameters
    ----------
    omega : ndarray, 1-D
        Strictly increasing frequencies [rad/s], > 0.
    L : ndarray of complex
        The open loop sampled on ``omega`` [-], finite and non-zero.
    pm_min : float
        Smallest phase margin allowed [rad].
    gm_min : float
        Smallest gain margin allowed [ratio].
    c_max : float
        The scan covers ``[1/c_max, c_max]`` [-].

    Returns
    -------
    float
        The largest admissible ``c`` [-]; 0 if no gain on the scan is admissible.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers, ``L`` not complex or real numbers (text,
        booleans and Python objects are refused), or a bound not a real number.
    ValueError
        If the grid is not strictly increasing, ``L`` is not finite and non-zero
        on it, ``pm_min`` or ``gm_min`` is not finite, or ``c_max`` is not > 1.

    Examples
    --------
    ``1/(s(s+1))`` keeps 45 deg of phase margin up to ``c = sqrt(2)`` (crossover at
    1 rad/s), and ``1/(s(s+1)^2)`` has a gain margin of 2 as it is:

    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.margins import max_admissible_gain
    >>> w = np.geomspace(0.01, 100.0, 500)
    >>> L = ct.tf([1.0], [1.0, 1.0, 0.0])(1j * w)
    >>> round(max_admissible_gain(w, L, pm_min=np.deg2rad(45.0), gm_min=1.0), 3)
    1.414
    >>> L3 = ct.tf([1.0], [1.0, 2.0, 1.0, 0.0])(1j * w)
    >>> round(max_admissible_gain(w, L3, pm_min=0.0, gm_min=2.0), 3)
    1.0
    """
    w = _grid(omega)
    x = np.log(w)
    Lv = _samples(w, L, "L")
    pm_min, gm_min = finite_scalar(pm_min, "pm_min"), finite_scalar(gm_min, "gm_min")
    c_max = positive_scalar(c_max, "c_max", unit="-")
    if c_max <= 1.0:
        raise ValueError(f"c_max must be > 1 (the scan covers [1/c_max, c_max]); got {c_max!r}")
    lm = np.log(np.abs(Lv))
    ph = np.unwrap(np.angle(Lv))
    pcs = np.array(phase_crossovers(x, ph, -np.inf))  # independent of c
    lm_pc = np.interp(pcs, x, lm) if pcs.size else pcs
    tail_max = np.maximum.accumulate(lm[::-1])[::-1]  # max of log|L| from each sample on

    def admissible(c: NDArray) -> NDArray[np.bool_]:
        """Whether each gain of ``c`` is admissible (one row of samples per gain)."""
        log_c = np.log(c)
        d = lm[None, :] + log_c[:, None]
        falls = (d[:, :-1] >= 0) & (d[:, 1:] < 0)
        crosses = falls.any(axis=1)
        i = np.argmax(falls, axis=1)  # the first 0 dB crossing downwards (where there is one)
        r = np.arange(c.size)
        with np.errstate(all="ignore"):  # rows without a crossing are discarded by `crosses`
            xb = x[i] - d[r, i] * (x[i + 1] - x[i]) / (d[r, i + 1] - d[r, i])
        once = tail_max[i + 1] + log_c < 0  # no second 0 dB crossing above omega_b
        above = pcs[None, :] > xb[:, None]
        with np.errstate(over="ignore"):  # the smallest gain margin above omega_b (inf: none)
            gm = np.exp(-(np.where(above, lm_pc[None, :], -np.inf).max(axis=1, initial=-np.inf)
                          + log_c))
        pm = _wrapped(np.pi + np.interp(xb, x, ph))
        return crosses & once & (pm >= pm_min) & (gm >= gm_min)

    scan = np.geomspace(1.0 / c_max, c_max, 161)  # 12 % steps
    rows = max(1, _SCAN_ELEMENTS // lm.size)  # gains per pass, so the arrays stay in cache
    ok = np.flatnonzero(np.concatenate([admissible(scan[i:i + rows])
                                        for i in range(0, scan.size, rows)]))
    if ok.size == 0:
        return 0.0
    i = int(ok[-1])
    if i == scan.size - 1:
        return float(scan[-1])
    lo, hi = scan[i], scan[i + 1]
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if admissible(np.array([mid]))[0] else (lo, mid)
        if hi / lo < 1 + 1e-9:
            break
    return float(lo)


def max_gain_with_s_peak(omega: NDArray, L: NDArray, pm_min: float, gm_min: float,
                         s_peak_max: float) -> tuple[float, str]:
    """The largest gain of the sampled loop ``L`` meeting PM, GM and a sensitivity peak bound.

    :func:`max_admissible_gain` for PM and GM first; if ``max |1/(1 + c L)|`` exceeds
    ``s_peak_max`` there, the gain is bisected down (the peak grows with the gain near the
    crossover) to the largest one within it (to a relative 1e-10), and PM and GM are
    checked again at that gain (a lower gain can break them on a conditionally stable loop,
    or lose the crossover).

    Parameters
    ----------
    omega : ndarray, 1-D
        Strictly increasing frequencies [rad/s], > 0.
    L : ndarray of complex
        The open loop at unit gain, sampled on ``omega`` [-].
    pm_min : float
        Smallest phase margin allowed [rad].
    gm_min : float
        Smallest gain margin allowed [ratio].
    s_peak_max : float
        Largest ``|S|`` allowed on the grid [ratio].

    Returns
    -------
    (float, str)
        The gain [-] and the bound that stops it (``"pm"`` or ``"gm"``, whichever has
        less slack, or ``"s_peak"``); ``(0.0, "")`` if no gain meets them.

    Raises
    ------
    TypeError
        As :func:`max_admissible_gain`.
    ValueError
        As :func:`max_admissible_gain`; also if ``s_peak_max`` is not > 0.

    Examples
    --------
    ``1/(s(s+1))``: PM >= 45 deg allows ``c = sqrt(2)``, where ``|S|`` peaks at 1.61; a
    peak of at most 1.5 lowers the gain:

    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.margins import max_gain_with_s_peak
    >>> w = np.geomspace(0.01, 100.0, 2000)
    >>> L = ct.tf([1.0], [1.0, 1.0, 0.0])(1j * w)
    >>> c, limit = max_gain_with_s_peak(w, L, np.deg2rad(45.0), 1.0, 1.5)
    >>> round(c, 3), limit
    (1.091, 's_peak')
    """
    def s_peak(gain: float) -> float:
        return float(np.max(np.abs(1.0 / (1.0 + gain * L))))

    s_peak_max = positive_scalar(s_peak_max, "s_peak_max", unit="-")
    c = max_admissible_gain(omega, L, pm_min, gm_min)
    L = _samples(_grid(omega), L, "L")  # an array (a list would not scale by the gain)
    if c <= 0:
        return 0.0, ""
    if s_peak(c) <= s_peak_max:
        m = loop_margins(omega, c * L)
        pm_slack = np.rad2deg(m.phase_margin) - np.rad2deg(pm_min)
        gm_slack = mag_to_db(m.gain_margin) - mag_to_db(gm_min)
        return c, "pm" if pm_slack <= gm_slack else "gm"
    lo, hi = 0.01 * c, c
    if s_peak(lo) > s_peak_max:
        return 0.0, ""
    while hi / lo > 1.0 + 1e-10:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if s_peak(mid) <= s_peak_max else (lo, mid)
    try:
        m = loop_margins(omega, lo * L)
    except ValueError:
        return 0.0, ""
    if m.phase_margin < pm_min or m.gain_margin < gm_min:
        return 0.0, ""
    return lo, "s_peak"
