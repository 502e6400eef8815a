"""Higher-order sinusoidal-input describing functions (HOSIDF) of reset elements.

For ``e_r = sin(omega t)`` the steady-state output of a reset element is
``u_r(t) = sum_n |H_n| sin(n omega t + angle H_n)`` (paper Eq. 5). With a
shaping filter ``C_s`` in the reset-trigger path, the trigger is
``e_s = C_s e_r`` and only its phase ``phi_s = angle C_s(j omega)`` matters in
open loop: the element resets at the zero crossings of
``sin(omega t + phi_s)``. The formula reduces to the paper's Eq. (6)-(7) for
``C_s = 1``.
"""

from __future__ import annotations

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from ._validate import as_frequencies, harmonic_order, siso_lti
from .lti import evaluate
from .reset import ResetElement

__all__ = ["hosidf", "hosidf_at_phase", "trigger_phase"]


def trigger_phase(shaping: ct.LTI | None, omega: NDArray[np.float64]) -> NDArray[np.float64]:
    """Phase ``phi_s = angle C_s(j omega)`` of the trigger relative to ``e_r`` [rad].

    Parameters
    ----------
    shaping : control.LTI or None
        Shaping filter ``C_s(s)`` in the reset-trigger path; None for ``C_s = 1``.
    omega : ndarray
        Angular frequencies [rad/s], > 0.

    Returns
    -------
    ndarray of float
        ``angle C_s(j omega)`` [rad] in ``(-pi, pi]``, the shape of ``omega``
        (zeros without a shaping filter).

    Raises
    ------
    ValueError
        If ``omega`` holds a value that is not finite or not > 0.

    Examples
    --------
    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.hosidf import trigger_phase
    >>> np.rad2deg(trigger_phase(ct.tf([1.0], [0.1, 1.0]), np.array([10.0]))).round(6).tolist()
    [-45.0]
    """
    if shaping is None:
        return np.zeros_like(omega)
    return np.angle(evaluate(shaping, omega))


def hosidf(R: ResetElement, omega: ArrayLike, n: int = 1, shaping: ct.LTI | None = None
           ) -> NDArray[np.complex128]:
    """n-th order HOSIDF ``H_n(omega)`` of a reset element.

    For ``e_r = sin(omega t)`` the steady-state output is
    ``u_r(t) = sum_n |H_n(omega)| sin(n omega t + angle H_n(omega))`` (paper Eq. 5).

    Parameters
    ----------
    R : ResetElement
        The element, any number of states.
    omega : array_like
        Input angular frequencies [rad/s], finite and > 0; any shape.
    n : int
        Harmonic order [-], >= 1. Even orders are identically zero.
    shaping : control.LTI, optional
        Shaping filter ``C_s(s)`` in the reset-trigger path; None for ``C_s = 1``.

    Returns
    -------
    ndarray of complex
        ``H_n(omega)`` [output units per input unit], the shape of ``omega``.

    Raises
    ------
    TypeError
        If ``R`` is not a :class:`~resetlab.reset.ResetElement`, ``omega`` is not
        real numbers (text, booleans, complex numbers and Python objects are refused)
        or ``shaping`` is not a python-control LTI.
    ValueError
        If ``omega`` holds a value that is not finite, not > 0 or outside
        :data:`resetlab._validate.FREQUENCY_RANGE`, ``n`` is not an integer >= 1,
        ``shaping`` is not SISO continuous-time, ``omega`` hits an eigenvalue of
        ``A_R`` on the imaginary axis, the element has no periodic steady state at a
        frequency, or ``H_n`` is not finite there (beyond double precision).

    Notes
    -----
    With ``Lambda = w^2 I + A_R^2``, ``Delta = I + e^{pi A_R/w}``,
    ``Delta_r = I + A_rho e^{pi A_R/w}``,
    ``Omega = Delta (I - Delta_r^{-1} A_rho Delta)`` and
    ``Theta_n = -(2jw/pi) e^{j n phi_s} Omega (w cos(phi_s) I - A_R sin(phi_s)) Lambda^{-1} B_R``:
    ``H_1 = C_R (jwI - A_R)^{-1} B_R + C_R (A_R - jwI)^{-1} Theta_1 + D_R`` and
    ``H_n = C_R (A_R - jnwI)^{-1} Theta_n`` for odd ``n >= 3`` [paper Eq. 6-7;
    Zhang et al. 2025 for the shaped trigger].

    References
    ----------
    Natu, Hu and HosseinNia, "Integrating Active Damping with Shaping-Filtered
    Reset Tracking Control for Piezo-Actuated Nanopositioning", Eq. (6)-(7).

    Examples
    --------
    The Clegg integrator (``gamma = 0``): ``|H_1| omega = sqrt(1 + 16/pi^2)`` at
    -38.15 deg, ``|H_3| = 4/(3 pi omega)``, no even harmonics:

    >>> import numpy as np
    >>> from resetlab import clegg, hosidf
    >>> w = np.array([1.0, 10.0])
    >>> h1 = hosidf(clegg(), w, 1)
    >>> (abs(h1) * w).round(6).tolist(), np.rad2deg(np.angle(h1)).round(2).tolist()
    ([1.618993, 1.618993], [-38.15, -38.15])
    >>> (abs(hosidf(clegg(), w, 3)) * 3 * np.pi * w / 4).round(9).tolist()
    [1.0, 1.0]
    >>> hosidf(clegg(), w, 2).tolist()
    [0j, 0j]
    """
    if not isinstance(R, ResetElement):
        raise TypeError(f"R must be a ResetElement; got {type(R).__name__}")
    w_in = as_frequencies(omega)
    n = harmonic_order(n)
    siso_lti(shaping, "shaping", allow_none=True)
    if n % 2 == 0:
        return np.zeros(w_in.shape, dtype=complex)
    w = w_in.reshape(-1)
    h = hosidf_at_phase(R, w, trigger_phase(shaping, w), n)
    bad = ~np.isfinite(h)
    if np.any(bad):
        raise ValueError(f"H_{n} is not finite at omega={float(w[bad][0])!r} rad/s "
                         f"({int(bad.sum())} of {w.size} frequencies): the element's "
                         "response there is beyond double precision")
    return h.reshape(w_in.shape)


def hosidf_at_phase(R: ResetElement, w: NDArray, phi: NDArray, n: int
                    ) -> NDArray[np.complex128]:
    """The HOSIDF of odd order ``n`` with the trigger phase given (what :func:`hosidf` computes).

    For callers that evaluate several orders on one grid: the trigger phase
    (:func:`trigger_phase`) is computed once and passed to each order. The arguments are
    taken as :func:`hosidf` checks them; nothing is checked again here.

    Parameters
    ----------
    R : ResetElement
        The reset element.
    w : ndarray of float, 1-D
        Angular frequencies [rad/s], finite and > 0.
    phi : ndarray of float
        The trigger phase ``angle C_s(j w)`` at each frequency [rad].
    n : int
        Odd harmonic order >= 1.

    Returns
    -------
    ndarray of complex
        ``H_n(j w)``, the shape of ``w``.

    Raises
    ------
    ValueError
        If the element has no periodic steady state at a frequency, or a frequency hits
        an eigenvalue of ``A_R`` on the imaginary axis.
    """
    if R.n_states == 1:
        return _hosidf_scalar(R, w, phi, n)
    theta = _theta(R, w, phi, n)  # (m, nr, 1)
    eye = np.eye(R.n_states)
    C, A, B = R.C_R, R.A_R, R.B_R
    resolvent_n = np.linalg.solve(A - 1j * n * w[:, None, None] * eye, theta)  # (A - jnwI)^-1 Theta
    h = (C @ resolvent_n)[:, 0, 0]
    if n == 1:
        h = h + (C @ np.linalg.solve(1j * w[:, None, None] * eye - A, B))[:, 0, 0] + R.D_R
    return h


def _hosidf_scalar(R: ResetElement, w: NDArray, phi: NDArray, n: int) -> NDArray[np.complex128]:
    """:func:`hosidf` of a one-state element: the formulas of its Notes with scalars.

    Every factor of ``Theta_n`` but ``-(2j w/pi) e^{j n phi_s}`` is real here, so the
    result is assembled from real arrays (no batched solve, no complex exponential).
    """
    a, b, c, g = float(R.A_R[0, 0]), float(R.B_R[0, 0]), float(R.C_R[0, 0]), float(R.A_rho[0, 0])
    with np.errstate(over="ignore", invalid="ignore"):  # a growing flow: refused just below
        e = np.exp(np.pi * a / w)
        jump = g * e  # the half-period map: checked as _check_steady_state checks it
        if not (np.max(np.abs(jump)) <= 1.0 + 1e-9) or np.min(np.abs(jump + 1.0)) < 1e-12:
            _check_steady_state(jump[:, None, None], w)
    w2 = w * w
    lam = w2 + a * a  # Lambda
    if np.any(np.abs(lam) < 1e-12 * w2):
        raise ValueError("omega hits an eigenvalue of A_R on the imaginary axis (Lambda singular)")
    delta = 1.0 + e
    big_omega = delta * (1.0 - g * delta / (1.0 + jump))
    k = (2.0 / np.pi) * w * big_omega * (w * np.cos(phi) - a * np.sin(phi)) * (b / lam)
    # Theta_n = -j k e^{j n phi} = k (sin n phi - j cos n phi); H_n = c Theta_n/(a - j n w)
    t_re, t_im = k * np.sin(n * phi), -k * np.cos(n * phi)
    nw = n * w
    scale = c / (a * a + nw * nw)
    h = np.empty(w.shape, dtype=complex)
    h.real = (t_re * a - t_im * nw) * scale
    h.imag = (t_re * nw + t_im * a) * scale
    if n == 1:  # + C_R (j w - A_R)^-1 B_R + D_R
        lin = (c * b) / lam
        h.real += R.D_R - a * lin
        h.imag -= w * lin
    return h


def _theta(R: ResetElement, w: NDArray, phi: NDArray, n: int) -> NDArray[np.complex128]:
    """``Theta_n(omega)`` of the shaped HOSIDF, batched over ``w`` -> (m, n_r, 1)."""
    A, B, rho = R.A_R, R.B_R, R.A_rho
    eye = np.eye(R.n_states)
    wb = w[:, None, None]
    if R.n_states == 1:
        e = np.exp(np.pi * A[0, 0] / w)[:, None, None]
    else:
        e = expm(np.pi * A[None, :, :] / wb)
    _check_steady_state(rho @ e, w)
    lam = wb**2 * eye + A @ A  # Lambda
    delta = eye + e
    delta_r = eye + rho @ e
    big_omega = delta @ (eye - np.linalg.solve(delta_r, rho @ delta))
    # |det Lambda| < 1e-12 w^(2 n_r), as det(Lambda/w^2): no power of w that could overflow
    if np.any(np.abs(np.linalg.det(lam / wb**2)) < 1e-12):
        raise ValueError("omega hits an eigenvalue of A_R on the imaginary axis (Lambda singular)")
    drive = (wb * np.cos(phi)[:, None, None] * eye - A * np.sin(phi)[:, None, None])
    v = np.linalg.solve(lam, np.broadcast_to(B, (w.size,) + B.shape))
    scale = -(2j * w / np.pi) * np.exp(1j * n * phi)
    return scale[:, None, None] * (big_omega @ (drive @ v))


def _check_steady_state(jump: NDArray, w: NDArray) -> None:
    """Refuse frequencies where the sine response has no (attracting) periodic steady state.

    Over each half period the state maps as ``x+ = -A_rho e^{pi A_R/omega} x + c``: the
    steady state the HOSIDF describes exists and is reached when the spectral radius of
    ``A_rho e^{pi A_R/omega}`` is at most 1 and ``Delta_r = I + A_rho e^{pi A_R/omega}`` is
    regular (no eigenvalue -1). A flow that grows faster than the resets contract it, or
    ``gamma = -1`` on an integrator, has none.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        ok = np.all(np.isfinite(jump), axis=(1, 2))
        eig = np.full(jump.shape[:2], np.inf, dtype=complex)
        eig[ok] = jump[ok, :, 0] if jump.shape[1] == 1 else np.linalg.eigvals(jump[ok])
        radius = np.max(np.abs(eig), axis=-1)
        near_minus_one = np.any(np.abs(eig + 1.0) < 1e-12, axis=-1)
    bad = (radius > 1.0 + 1e-9) | near_minus_one
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"no periodic steady state at omega={float(w[i])!r} rad/s: the half-period map "
            f"A_rho expm(pi A_R/omega) has spectral radius {float(radius[i]):.6g}"
            + (" and an eigenvalue -1" if near_minus_one[i] else "")
            + " (allowed: radius <= 1 and no eigenvalue -1); the reset element's flow is "
            "unstable at this frequency or A_rho = -1 meets an integrator")
