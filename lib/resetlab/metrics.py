"""Array metrics: RMS, zero crossings, first harmonics, crossing frequencies, and the
Table VI characteristics (omega_b, PM, GM, omega_c) of responses known only on a grid."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from ._validate import as_frequencies, positive_scalar
from .units import db_to_mag, mag_to_db

__all__ = ["rms", "sign_changes", "count_sign_changes", "first_crossing", "fourier_coefficient",
           "ResponseCharacteristics", "open_loop_crossover", "phase_crossovers",
           "response_characteristics"]


def rms(x: ArrayLike) -> float:
    """Root mean square of a finite 1-D signal."""
    a = np.asarray(x, dtype=float)
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError("x must be a non-empty finite array")
    return float(np.sqrt(np.mean(a * a)))


def sign_changes(x: ArrayLike) -> NDArray[np.intp]:
    """Indices ``k`` where ``x[k-1]`` and ``x[k]`` have strictly opposite signs.

    Samples that are exactly zero take the sign of the previous non-zero sample,
    so a signal touching zero and returning counts no crossing, and one that
    passes through an exact zero counts one.
    """
    a = np.sign(np.asarray(x, dtype=float))
    # carry the last non-zero sign forward over exact zeros
    idx = np.where(a != 0, np.arange(a.size), 0)
    np.maximum.accumulate(idx, out=idx)
    s = a[idx]
    return np.flatnonzero((s[1:] * s[:-1]) < 0) + 1


def count_sign_changes(x: ArrayLike, periodic: bool = False) -> int:
    """Number of sign changes of ``x``; with ``periodic`` the wrap-around counts too."""
    a = np.asarray(x, dtype=float)
    n = sign_changes(np.concatenate([a, a[:1]]) if periodic else a).size
    return int(n)


def first_crossing(f: Callable[[NDArray], NDArray], grid: NDArray, level: float = 0.0,
                   start: float | None = None) -> float | None:
    """First ``x`` on ``grid`` (above ``start``) where ``f(x) - level`` changes sign, refined.

    ``f`` must be vectorised and continuous; the bracket found on the grid is
    refined with Brent's method. Returns None if no crossing is on the grid.
    """
    g = np.asarray(grid, dtype=float)
    if start is not None:
        g = g[g > start]
    v = f(g) - level
    k = sign_changes(v)
    if k.size == 0:
        return None
    i = int(k[0])
    return float(brentq(lambda x: float(f(np.array([x]))[0] - level), g[i - 1], g[i],
                        xtol=1e-12 * g[i], rtol=1e-14))


def fourier_coefficient(x: ArrayLike, t: ArrayLike, omega: float, n: int = 1) -> complex:
    """Complex amplitude ``c`` with ``x ~ |c| sin(n omega t + angle c)`` over whole periods.

    ``t`` must be uniformly sampled and span an integer number of periods of
    ``omega`` (the caller's responsibility; the result is a DFT bin).
    """
    x = np.asarray(x, dtype=float)
    t = np.asarray(t, dtype=float)
    # x = a sin + b cos  ->  c = a + j b  gives |c| sin(wt + angle c)
    a = 2.0 * np.mean(x * np.sin(n * omega * t))
    b = 2.0 * np.mean(x * np.cos(n * omega * t))
    return complex(a, b)


@dataclass(frozen=True)
class ResponseCharacteristics:
    """Table VI quantities of a sampled open loop ``L`` and closed loop ``T``.

    Attributes
    ----------
    omega_b : float
        First 0 dB crossing of ``|L|`` [rad/s].
    phase_margin : float
        ``pi + angle L(j omega_b)`` (unwrapped phase) [rad].
    gain_margin : float
        Smallest ``1/|L|`` at a phase crossover above ``omega_b`` [ratio] (``inf``: none).
    omega_pc : float
        That phase crossover [rad/s] (``nan``: none on the grid).
    omega_c : float
        First frequency where ``|T|`` leaves the +-``band_db`` band [rad/s].
    """

    omega_b: float
    phase_margin: float
    gain_margin: float
    omega_pc: float
    omega_c: float



def _interp_crossing(x: NDArray, v: NDArray, level: float, after: float = -np.inf
                     ) -> float | None:
    """First ``x`` (above ``after``) where ``v`` crosses ``level``, linear between samples."""
    d = v - level
    for k in sign_changes(d):
        x0 = x[k - 1] + (x[k] - x[k - 1]) * d[k - 1] / (d[k - 1] - d[k])
        if x0 > after:
            return float(x0)
    return None


def phase_crossovers(x: NDArray, ph: NDArray, after: float) -> list[float]:
    """Every ``x`` above ``after`` where the unwrapped phase passes an odd multiple of pi."""
    q = np.floor((ph + np.pi) / (2.0 * np.pi))  # changes where ph passes -pi + 2 pi k
    out = []
    for k in np.flatnonzero(np.diff(q) != 0) + 1:
        level = (2.0 * max(q[k - 1], q[k]) - 1.0) * np.pi
        x0 = x[k - 1] + (x[k] - x[k - 1]) * (level - ph[k - 1]) / (ph[k] - ph[k - 1])
        if x0 > after:
            out.append(float(x0))
    return out


def _sampled(omega: ArrayLike, *responses: ArrayLike) -> tuple[NDArray, ...]:
    w = as_frequencies(omega).reshape(-1)
    if w.size < 2 or np.any(np.diff(w) <= 0):
        raise ValueError("omega must be a strictly increasing grid of at least 2 frequencies")
    out = tuple(np.asarray(v, dtype=complex).reshape(-1) for v in responses)
    if any(v.shape != w.shape for v in out):
        raise ValueError(f"each response must have omega's {w.size} points; got "
                         f"{[v.size for v in out]}")
    return (w,) + out


def open_loop_crossover(omega: ArrayLike, L: ArrayLike) -> float:
    """First 0 dB crossing of a sampled ``|L|`` [rad/s] (dB linear in ``log omega`` between
    samples); see :func:`response_characteristics`.

    Raises
    ------
    ValueError
        If ``|L|`` does not cross 0 dB on the grid.
    """
    w, L = _sampled(omega, L)
    xb = _interp_crossing(np.log(w), mag_to_db(L), 0.0)
    if xb is None:
        raise ValueError(f"|L| does not cross 0 dB on omega in [{w[0]:.4g}, {w[-1]:.4g}] "
                         "rad/s; widen the grid")
    return float(np.exp(xb))


def response_characteristics(omega: ArrayLike, L: ArrayLike, T: ArrayLike,
                             band_db: float = 3.0) -> ResponseCharacteristics:
    """omega_b, PM, GM and omega_c of sampled responses (paper Table VI).

    Between samples, the magnitude in dB and the unwrapped phase are
    interpolated linearly in ``log omega``. omega_b is the first 0 dB crossing
    of ``|L|``; PM ``= pi + angle L`` there; phase crossovers are where the
    unwrapped phase of ``L`` passes an odd multiple of ``pi`` above omega_b,
    and GM is the smallest ``1/|L|`` among them (as
    :meth:`resetlab.loop.DualLoop.margins`); omega_c is the first frequency
    where ``|T|`` leaves +-``band_db`` dB (as :meth:`DualLoop.bandwidth`).

    Parameters
    ----------
    omega : array_like, 1-D
        Strictly increasing frequencies [rad/s], > 0, dense enough that the
        phase of ``L`` changes by less than pi between neighbours.
    L, T : array_like, complex
        Open and closed loop at ``omega``.
    band_db : float
        Half-width of the closed-loop band [dB], > 0.

    Raises
    ------
    ValueError
        If the grid does not hold the 0 dB crossing of ``|L|``, ``|T|`` starts
        outside the band or never leaves it.
    """
    w, L, T = _sampled(omega, L, T)
    band = positive_scalar(band_db, "band_db", unit="dB")
    x, mag, ph, tm = np.log(w), mag_to_db(L), np.unwrap(np.angle(L)), mag_to_db(T)
    xb = np.log(open_loop_crossover(w, L))
    pm = np.pi + float(np.interp(xb, x, ph))
    xpc, gm = None, np.inf
    for xc in phase_crossovers(x, ph, xb):  # the smallest margin counts (as DualLoop.margins)
        g = float(db_to_mag(-np.interp(xc, x, mag)))
        if g < gm:
            xpc, gm = xc, g
    if abs(tm[0]) >= band:
        raise ValueError(f"|T| is outside +-{band:g} dB at omega[0]={w[0]!r}; start lower")
    found = [c for c in (_interp_crossing(x, tm, -band), _interp_crossing(x, tm, band))
             if c is not None]
    if not found:
        raise ValueError(f"|T| stays within +-{band:g} dB on the whole grid; widen it")
    return ResponseCharacteristics(float(np.exp(xb)), pm, gm,
                                   np.nan if xpc is None else float(np.exp(xpc)),
                                   float(np.exp(min(found))))
