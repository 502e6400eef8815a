"""Independent reference implementations the tests hold the library against.

``periodic_reset_response`` computes the exact periodic steady state of a
reset element driven by ``sin(omega t)`` whose trigger is
``sin(omega t + phi)`` (a shaped trigger in open loop), by integrating the
flow exactly with an augmented matrix exponential between the resets, and
Fourier-analyses the output with Gauss-Legendre quadrature on each smooth
segment. It shares no code with :mod:`resetlab.hosidf`.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def _segment_states(A, B, x0, t0, times, omega):
    """Exact x(t) on one flow segment starting at (t0, x0), input sin(omega t)."""
    n = A.shape[0]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = A
    M[:n, n] = B[:, 0]  # input = first oscillator state = sin
    M[n, n + 1] = omega  # d/dt sin = omega cos
    M[n + 1, n] = -omega  # d/dt cos = -omega sin
    z0 = np.concatenate([x0, [np.sin(omega * t0), np.cos(omega * t0)]])
    E = expm(M[None, :, :] * (times - t0)[:, None, None])
    return (E @ z0)[:, :n]


def periodic_reset_response(A, B, C, D, A_rho, omega, phi, orders=(1, 3, 5), nodes=96):
    """Harmonics ``H_n`` (u_r = sum |H_n| sin(n w t + angle H_n)) of the steady state."""
    A = np.atleast_2d(np.asarray(A, float))
    B = np.asarray(B, float).reshape(-1, 1)
    C = np.asarray(C, float).reshape(1, -1)
    rho = np.atleast_2d(np.asarray(A_rho, float))
    n = A.shape[0]
    half = np.pi / omega
    t0 = (np.pi - phi) / omega  # a zero crossing of the trigger sin(w t + phi)
    # particular flow over one half period from x0 = 0, then the reset fixed point:
    p = _segment_states(A, B, np.zeros(n), t0, np.array([t0 + half]), omega)[0]
    phi_half = expm(A * half)
    x0 = -np.linalg.solve(np.eye(n) + rho @ phi_half, rho @ p)  # x+ = A_rho x- = -x0
    g, wts = np.polynomial.legendre.leggauss(nodes)
    t_all, u_all, w_all = [], [], []
    for seg in range(2):  # second half: x -> -x, input -> -input (half-wave symmetry)
        t = t0 + seg * half + (g + 1) * half / 2
        xs = _segment_states(A, B, x0, t0, t - seg * half, omega) * (-1) ** seg
        t_all.append(t)
        u_all.append((xs @ C.T)[:, 0] + D * np.sin(omega * t))
        w_all.append(wts * half / 2)
    t, u, wq = (np.concatenate(x) for x in (t_all, u_all, w_all))
    return {k: 1j * (omega / np.pi) * np.sum(wq * u * np.exp(-1j * k * omega * t))
            for k in orders}
