"""Reset elements: the general state-space element, Clegg, GFORE and CgLp.

A reset element (paper Eq. 1-3) flows as ``x' = A_R x + B_R e_r`` and jumps
``x+ = A_rho x`` when its trigger crosses zero (and ``(A_rho - I) x != 0``);
its output is ``u_r = C_R x + D_R e_r``. The CgLp of the paper (Eq. 17-21)
is a proportional FORE (PFORE, a FORE with feedthrough) in series with a gain
``k_c`` and a lead-lag filter ``C_l``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import describe, finite_scalar, positive_scalar, siso_lti
from .lti import frequency_response, lead_lag

__all__ = ["ResetElement", "clegg", "gfore", "pfore", "CgLp", "design_cglp", "cglp_omega_r"]


def _matrix(value: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        arr = np.atleast_2d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real matrix or scalar; got {describe(value)}") from exc
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 2-D; got {arr.ndim} dimensions")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; got {describe(value)}")
    return arr


@dataclass(frozen=True)
class ResetElement:
    """A reset element ``(A_R, B_R, C_R, D_R, A_rho)`` (paper Eq. 1).

    Parameters
    ----------
    A_R : array_like, (n_r, n_r)
        State matrix of the flow [1/s].
    B_R : array_like, (n_r, 1)
        Input matrix.
    C_R : array_like, (1, n_r)
        Output matrix.
    D_R : float
        Feedthrough.
    A_rho : array_like, (n_r, n_r)
        Reset matrix ``diag(gamma_1, ..., gamma_nr)`` with every ``|gamma_i| <= 1``.
        A scalar is broadcast to ``gamma I``.

    Scalars are accepted for one-state elements. The arrays are stored as
    read-only float arrays; the object is frozen.
    """

    A_R: NDArray[np.float64]
    B_R: NDArray[np.float64]
    C_R: NDArray[np.float64]
    D_R: float
    A_rho: NDArray[np.float64]
    _n: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        a = _matrix(self.A_R, "A_R")
        if a.shape[0] != a.shape[1]:
            raise ValueError(f"A_R must be square; got shape {a.shape}")
        n = a.shape[0]
        b = _matrix(self.B_R, "B_R").reshape(-1, 1) if np.size(self.B_R) == n else None
        if b is None:
            raise ValueError(f"B_R must have shape ({n}, 1) to match A_R; got {np.shape(self.B_R)}")
        c = _matrix(self.C_R, "C_R")
        if c.size != n:
            raise ValueError(f"C_R must have shape (1, {n}) to match A_R; got {c.shape}")
        c = c.reshape(1, n)
        d = finite_scalar(self.D_R, "D_R")
        rho = _matrix(self.A_rho, "A_rho")
        if rho.shape == (1, 1) and n > 1:
            rho = rho[0, 0] * np.eye(n)
        if rho.shape != (n, n):
            raise ValueError(f"A_rho must be square of shape ({n}, {n}); got {rho.shape}")
        if np.any(rho != np.diag(np.diag(rho))):
            raise ValueError(f"A_rho must be diagonal, diag(gamma_1..gamma_n); got {rho.tolist()}")
        if np.any(np.abs(np.diag(rho)) > 1):
            raise ValueError(f"A_rho entries gamma must satisfy |gamma| <= 1; got {np.diag(rho)}")
        for name, arr in (("A_R", a), ("B_R", b), ("C_R", c), ("A_rho", rho)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "D_R", d)
        object.__setattr__(self, "_n", n)

    @property
    def n_states(self) -> int:
        """Number of states n_r."""
        return self._n

    @property
    def gamma(self) -> NDArray[np.float64]:
        """Reset factors, the diagonal of A_rho."""
        return np.diag(self.A_rho)

    @property
    def base_linear(self) -> ct.StateSpace:
        """Base-linear system ``R_bl(s) = C_R (sI - A_R)^-1 B_R + D_R`` (paper Eq. 3)."""
        return ct.ss(self.A_R, self.B_R, self.C_R, self.D_R)

    def without_feedthrough(self) -> "ResetElement":
        """The same element with ``D_R = 0`` (the reset part alone)."""
        return ResetElement(self.A_R, self.B_R, self.C_R, 0.0, self.A_rho)


def clegg(gamma: float = 0.0) -> ResetElement:
    """Clegg integrator: ``A_R = 0, B_R = C_R = 1, D_R = 0, A_rho = gamma`` (default 0)."""
    return ResetElement(0.0, 1.0, 1.0, 0.0, gamma)


def gfore(omega_alpha: float, omega_beta: float, gamma: float) -> ResetElement:
    """Generalised first-order reset element (paper Eq. 4).

    ``A_R = -omega_alpha, B_R = omega_beta, C_R = 1, D_R = 0, A_rho = gamma``,
    with ``omega_alpha >= 0`` and ``omega_beta > 0`` [rad/s], ``|gamma| <= 1``.
    """
    wa = finite_scalar(omega_alpha, "omega_alpha")
    if wa < 0:
        raise ValueError(f"omega_alpha must be >= 0 [rad/s]; got {wa!r}")
    wb = positive_scalar(omega_beta, "omega_beta")
    return ResetElement(-wa, wb, 1.0, 0.0, gamma)


def pfore(omega_r: float, D_r: float, gamma: float) -> ResetElement:
    """Proportional FORE of the CgLp (paper Eq. 18): ``-w_r, 1, w_r, D_r, gamma``."""
    wr = positive_scalar(omega_r, "omega_r")
    return ResetElement(-wr, 1.0, wr, D_r, gamma)


def cglp_omega_r(omega_l: float, gamma: float) -> float:
    """``omega_r = omega_l / sqrt(1 + (4(1-gamma)/(pi(1+gamma)))^2)`` (paper Eq. 21) [rad/s]."""
    wl = positive_scalar(omega_l, "omega_l")
    g = _check_gamma(gamma)
    return wl / np.sqrt(1.0 + (4.0 * (1.0 - g) / (np.pi * (1.0 + g))) ** 2)


def _check_gamma(gamma: float) -> float:
    g = finite_scalar(gamma, "gamma")
    if not -1.0 < g <= 1.0:
        raise ValueError(f"gamma must be in (-1, 1] for a CgLp; got {g!r}")
    return g


@dataclass(frozen=True)
class CgLp:
    """Constant-gain lead-in-phase element (paper Eq. 17-21).

    ``CgLp = R k_c C_l(s)``: the PFORE ``R`` (``A_R = -w_r, B_R = 1,
    C_R = w_r, D_R = w_l/(w_f - w_l), A_rho = gamma``), the gain
    ``k_c = (w_f - w_l)/w_f`` and the lead-lag ``C_l = (1 + s/w_l)/(1 + s/w_f)``.
    Construct it with :meth:`from_corners` or :func:`design_cglp`.
    """

    omega_l: float
    omega_f: float
    gamma: float
    omega_r: float
    D_r: float
    k_c: float

    @classmethod
    def from_corners(cls, omega_l: float, omega_f: float, gamma: float) -> "CgLp":
        """CgLp from its corners ``omega_l < omega_f`` [rad/s] and reset factor ``gamma``."""
        wl = positive_scalar(omega_l, "omega_l")
        wf = positive_scalar(omega_f, "omega_f")
        if wf <= wl:
            raise ValueError(f"omega_f must be > omega_l; got omega_f={wf!r}, omega_l={wl!r}")
        g = _check_gamma(gamma)
        return cls(wl, wf, g, cglp_omega_r(wl, g), wl / (wf - wl), (wf - wl) / wf)  # Eq. 18-21

    @property
    def reset_element(self) -> ResetElement:
        """The PFORE with its feedthrough ``D_r`` (paper Eq. 18)."""
        return pfore(self.omega_r, self.D_r, self.gamma)

    @property
    def lead_lag(self) -> ct.TransferFunction:
        """``C_l(s)`` of paper Eq. (19)."""
        return lead_lag(self.omega_l, self.omega_f)

    @property
    def linear_part(self) -> ct.TransferFunction:
        """``k_c C_l(s)``, the linear part in series after the reset element."""
        return self.k_c * self.lead_lag

    @property
    def base_linear(self) -> ct.LTI:
        """Base-linear CgLp ``R_bl k_c C_l`` (unity gain at DC and high frequency)."""
        return self.reset_element.base_linear * self.linear_part

    def hosidf(self, omega: ArrayLike, n: int = 1, shaping: ct.LTI | None = None
               ) -> NDArray[np.complex128]:
        """n-th HOSIDF of the whole CgLp, ``H_n(omega) k_c C_l(j n omega)``."""
        from .hosidf import hosidf

        h = hosidf(self.reset_element, omega, n=n, shaping=shaping)
        return h * frequency_response(self.linear_part, n * np.asarray(omega, dtype=float))


def design_cglp(phase_lead: float, omega_c: float, omega_l: float, gamma: float,
                shaping: ct.LTI | None = None) -> CgLp:
    """CgLp with first-harmonic phase ``phase_lead`` at ``omega_c``, given ``omega_l``.

    Solves for ``omega_f`` in closed form (DESIGN.md §3): with ``a + jb`` the
    first HOSIDF of the bare FORE ``w_r/(s + w_r)`` (with reset and shaping)
    at ``omega_c`` and ``Q = tan(phase_lead - atan(omega_c/omega_l))``,
    ``omega_f`` is the larger positive root of ``k1 w^2 + k2 w + k3 = 0`` that
    gives the requested phase and exceeds ``omega_l``.

    Parameters
    ----------
    phase_lead : float
        Wanted first-harmonic phase of the CgLp at ``omega_c`` [rad].
    omega_c : float
        Frequency where the phase is wanted [rad/s], > 0.
    omega_l : float
        Lead corner [rad/s], > 0.
    gamma : float
        Reset factor in (-1, 1].
    shaping : control.LTI, optional
        Shaping filter in the reset-trigger path.

    Raises
    ------
    ValueError
        If no ``omega_f > omega_l`` reaches ``phase_lead`` at ``omega_c``.
    """
    from .hosidf import hosidf

    theta = finite_scalar(phase_lead, "phase_lead")
    wc = positive_scalar(omega_c, "omega_c")
    wl = positive_scalar(omega_l, "omega_l")
    g = _check_gamma(gamma)
    siso_lti(shaping, "shaping", allow_none=True)
    wr = cglp_omega_r(wl, g)
    fore = ResetElement(-wr, 1.0, wr, 0.0, g)
    h = complex(hosidf(fore, np.array([wc]), n=1, shaping=shaping)[0])
    a, b = h.real, h.imag
    q = np.tan(theta - np.arctan(wc / wl))
    k1 = a * q - b
    k2 = b * wc * q + b * wl + a * wc - (a - 1.0) * wl * q
    k3 = -wc * wl * (b * q + a - 1.0)
    roots = np.roots([k1, k2, k3]) if abs(k1) > 1e-300 else np.array([-k3 / k2])
    found = []
    for wf in sorted(r.real for r in roots if abs(r.imag) < 1e-9 * abs(r) and r.real > wl):
        cg = CgLp.from_corners(wl, wf, g)
        got = float(np.angle(cg.hosidf(np.array([wc]), 1, shaping)[0]))
        if abs(got - theta) < 1e-8:
            found.append(cg)
    if not found:
        raise ValueError(
            f"phase_lead={theta!r} rad ({np.rad2deg(theta):.3f} deg) is not reachable at "
            f"omega_c={wc!r} rad/s with omega_l={wl!r} rad/s and gamma={g!r}: no omega_f > omega_l"
        )
    return found[-1]
