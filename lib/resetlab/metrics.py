"""Array metrics: RMS, zero crossings, first harmonics, crossing frequencies."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

__all__ = ["rms", "sign_changes", "count_sign_changes", "first_crossing", "fourier_coefficient",
           "characteristics_on_grid"]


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


def _interp_root(x: NDArray, y: NDArray, i: int) -> float:
    """Root of ``y`` between samples ``i`` and ``i + 1``, linear in ``log x``."""
    lx = np.log(x[i:i + 2])
    return float(np.exp(lx[0] - y[i] * (lx[1] - lx[0]) / (y[i + 1] - y[i])))


def characteristics_on_grid(omega: ArrayLike, L: ArrayLike, band_db: float = 3.0
                            ) -> tuple[float, float, float, float]:
    """``(omega_b, PM, GM, omega_c)`` of an open loop sampled on an increasing grid.

    The sampled counterpart of :meth:`resetlab.loop.DualLoop.margins` and
    ``bandwidth``, for responses known only on a grid (measured data, or a fit's
    inner loop): every crossing is located by linear interpolation in
    log-frequency of ``log|L|``, the phase, ``Im L/|L|`` and ``|20 log10 |T|| - 3``.

    Returns
    -------
    omega_b : float
        First 0 dB crossing of ``|L|`` [rad/s] (nan if none).
    phase_margin : float
        ``pi + angle L(omega_b)`` [rad].
    gain_margin : float
        Smallest ``1/|L|`` over the phase crossovers above ``omega_b`` [ratio] (inf if none).
    omega_c : float
        First frequency where ``|L/(1 + L)|`` leaves +-``band_db`` dB [rad/s] (nan if none).
    """
    w = np.asarray(omega, dtype=float)
    L = np.asarray(L, dtype=complex)
    logmag = np.log(np.abs(L))
    down = np.flatnonzero((logmag[:-1] >= 0) & (logmag[1:] < 0))
    if down.size == 0:
        return (np.nan,) * 4
    i = int(down[0])
    wb = _interp_root(w, logmag, i)
    t = (np.log(wb) - np.log(w[i])) / (np.log(w[i + 1]) - np.log(w[i]))
    pm = np.pi + float(np.angle(np.exp(1j * (np.angle(L[i]) + t * np.angle(L[i + 1] / L[i])))))
    s = L.imag / np.abs(L)
    pc = np.flatnonzero((w[:-1] > wb) & (np.sign(s[:-1]) != np.sign(s[1:])) & (L.real[:-1] < 0))
    gm = np.inf
    for j in pc:
        tj = (np.log(_interp_root(w, s, int(j))) - np.log(w[j])) / (np.log(w[j + 1]) - np.log(w[j]))
        gm = min(gm, float(np.exp(-(logmag[j] + tj * (logmag[j + 1] - logmag[j])))))
    t_dev = np.abs(20.0 * np.log10(np.abs(L / (1.0 + L)))) - band_db
    out = np.flatnonzero(t_dev > 0)
    wc = _interp_root(w, t_dev, int(out[0]) - 1) if out.size and out[0] > 0 else np.nan
    return wb, pm, gm, wc
