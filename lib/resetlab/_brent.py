"""Brent's method on many brackets at once: one vectorised evaluation per step for all.

A loop's margins refine several crossings of one frequency response (the 0 dB crossing and
every phase crossover), and each evaluation of a loop costs about a millisecond, nearly all
of it per call, not per frequency. :func:`brentq_many` runs Brent's method on every bracket
side by side and evaluates the function once per step at the current point of every bracket
still searching.

Written here because no library does this with scipy's steps: ``scipy.optimize.brentq`` takes
one bracket and a scalar function, and scipy's vectorised root finder
(``scipy.optimize.elementwise.find_root``) is Chandrupatla's method, whose roots differ from
Brent's in the last bits. Each bracket here takes exactly the steps of scipy's ``brentq`` (the
same arithmetic on the same doubles), so every root is the one ``brentq`` returns, bit for bit,
when the vectorised function gives each point the value it gives that point alone; the tests
hold it against ``brentq``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Sequence

import numpy as np
from numpy.typing import NDArray

#: scipy's ``brentq`` defaults: its iteration limit and the smallest relative tolerance.
MAXITER = 100
RTOL_MIN = 4.0 * float(np.finfo(float).eps)


def _brent(xa: float, xb: float, xtol: float, rtol: float,
           maxiter: int) -> Generator[float, float, float]:
    """Brent's method on ``[xa, xb]`` as a coroutine: yields each point to evaluate, is sent
    the function's value there, and returns the root (scipy's ``brentq`` steps)."""
    xpre, xcur = xa, xb
    fpre = yield xpre
    fcur = yield xcur
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError(f"f(a) and f(b) must have different signs; got f({xa!r}) = {fpre!r} "
                         f"and f({xb!r}) = {fcur!r}")
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre  # the root lies between xcur and xblk
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):  # xcur the best point so far
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        step_ok = False
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # secant
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # inverse quadratic
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            step_ok = 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta)
        if step_ok:
            spre, scur = scur, stry
        else:  # bisection
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = yield xcur
    raise RuntimeError(f"Brent's method did not converge on [{xa!r}, {xb!r}] in {maxiter} "
                       f"iterations; last point {xcur!r}")


def brentq_many(f: Callable[[NDArray[np.float64], NDArray[np.intp]], NDArray[np.float64]],
                a: Sequence[float], b: Sequence[float], xtol: Sequence[float],
                rtol: float, maxiter: int = MAXITER) -> list[float]:
    """A root of ``f`` in each bracket ``[a[i], b[i]]``, by Brent's method side by side.

    Parameters
    ----------
    f : callable
        ``f(x, which)``: the function of bracket ``which[k]`` at ``x[k]``, for every ``k``
        (vectorised; both arrays 1-D of one length).
    a, b : sequence of float
        The brackets' ends; ``f`` changes sign (or vanishes) on each.
    xtol : sequence of float
        Each bracket's absolute tolerance, > 0.
    rtol : float
        The relative tolerance, >= 4 eps (scipy's bound).
    maxiter : int
        Iterations per bracket before giving up.

    Returns
    -------
    list of float
        The roots, in the brackets' order: each the one ``scipy.optimize.brentq(f_i, a[i],
        b[i], xtol=xtol[i], rtol=rtol, maxiter=maxiter)`` returns.

    Raises
    ------
    ValueError
        If the inputs' lengths differ, a tolerance is out of range, ``f`` has the same sign
        at both ends of a bracket, or ``f`` returns a value that is not a finite number.
    RuntimeError
        If a bracket has not converged after ``maxiter`` iterations.
    """
    n = len(a)
    if len(b) != n or len(xtol) != n:
        raise ValueError(f"a, b and xtol must have one length; got {n}, {len(b)} and "
                         f"{len(xtol)}")
    if not all(t > 0 for t in xtol):
        raise ValueError(f"xtol must be > 0; got {list(xtol)!r}")
    if not rtol >= RTOL_MIN:
        raise ValueError(f"rtol must be >= {RTOL_MIN!r} (4 eps); got {rtol!r}")
    solvers = [_brent(float(a[i]), float(b[i]), float(xtol[i]), float(rtol), maxiter)
               for i in range(n)]
    roots: list[float] = [math.nan] * n
    asked = {i: next(s) for i, s in enumerate(solvers)}
    while asked:
        which = np.fromiter(asked, dtype=np.intp, count=len(asked))
        x = np.array([asked[i] for i in which.tolist()])
        values = np.asarray(f(x, which), dtype=float)
        if values.shape != x.shape:
            raise ValueError(f"f must return one value per point; got shape {values.shape} "
                             f"for {x.size} points")
        for i, xi, v in zip(which.tolist(), x.tolist(), values.tolist(), strict=True):
            if not math.isfinite(v):
                raise ValueError(f"f of bracket {i} is {v!r} at x = {xi!r}; Brent's method "
                                 "needs a finite value")
            try:
                asked[i] = solvers[i].send(v)
            except StopIteration as done:
                roots[i] = done.value
                del asked[i]
    return roots
