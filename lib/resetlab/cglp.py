"""The constant-gain lead-in-phase element (CgLp, paper Eq. 17-21) and its design.

A CgLp is a proportional FORE (PFORE, a FORE with feedthrough ``D_R``) in
series with a gain ``k_c`` and a lead-lag filter ``C_l``; its first harmonic
has nearly unit gain with a phase lead. :func:`design_cglp` solves the lag
corner ``omega_f`` for a wanted phase at a crossover in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_frequencies, finite_scalar, positive_scalar, siso_lti
from .hosidf import hosidf
from .lti import evaluate, lead_lag
from .margins import first_crossing
from .reset import ResetElement, pfore

__all__ = ["CgLp", "design_cglp", "cglp_omega_r"]


def cglp_omega_r(omega_l: float, gamma: float) -> float:
    """Corner ``omega_r`` of the PFORE that puts the CgLp's phase lead at ``omega_l``.

    ``omega_r = omega_l / sqrt(1 + (4(1-gamma)/(pi(1+gamma)))^2)`` (paper Eq. 21).

    Parameters
    ----------
    omega_l : float
        Lead corner of the CgLp [rad/s], > 0.
    gamma : float
        Reset factor [-], in (-1, 1].

    Returns
    -------
    float
        ``omega_r`` [rad/s].

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``omega_l <= 0`` or ``gamma`` is outside (-1, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab import cglp_omega_r
    >>> round(float(cglp_omega_r(100.0, 0.0)), 6)  # 100/sqrt(1 + 16/pi^2)
    61.766782
    >>> float(cglp_omega_r(100.0, 1.0))  # no reset: omega_r = omega_l
    100.0
    """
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

    Attributes
    ----------
    omega_l, omega_f : float
        Lead and lag corners of ``C_l`` [rad/s].
    gamma : float
        Reset factor ``A_rho`` [-].
    omega_r : float
        Corner of the PFORE [rad/s] (Eq. 21).
    D_R : float
        Feedthrough of the PFORE [-] (Eq. 18).
    k_c : float
        Gain correction [-] (Eq. 20).

    See Also
    --------
    design_cglp : the CgLp with a wanted phase lead at a crossover.

    Notes
    -----
    The base-linear CgLp ``R_bl k_c C_l`` has unity gain at DC and at high
    frequency; its first harmonic keeps nearly unit gain in between, with a
    phase lead around ``omega_l``.

    References
    ----------
    Natu, Hu and HosseinNia, "Integrating Active Damping with Shaping-Filtered
    Reset Tracking Control for Piezo-Actuated Nanopositioning", Eq. (17)-(21).

    Examples
    --------
    The 15 deg CgLp of the paper's Table II (Case 4):

    >>> import numpy as np
    >>> from resetlab import CgLp
    >>> from resetlab.units import hz_to_rad, rad_to_hz
    >>> cg = CgLp.from_corners(hz_to_rad(205.548), hz_to_rad(672.3213), gamma=0.0)
    >>> round(float(rad_to_hz(cg.omega_r)), 4)
    126.9604
    >>> h = cg.hosidf(np.array([1e-3, hz_to_rad(316.2), 1e7]), 1)
    >>> np.abs(h).round(3).tolist()  # unity gain at DC and at high frequency
    [1.0, 0.99, 1.0]
    >>> round(float(np.rad2deg(np.angle(h[1]))), 2)  # the phase lead at 316.2 Hz
    15.0
    """

    omega_l: float
    omega_f: float
    gamma: float
    omega_r: float
    D_R: float
    k_c: float

    @classmethod
    def from_corners(cls, omega_l: float, omega_f: float, gamma: float) -> "CgLp":
        """CgLp from its corners ``omega_l < omega_f`` [rad/s] and reset factor ``gamma``.

        Parameters
        ----------
        omega_l : float
            Lead corner [rad/s], > 0.
        omega_f : float
            Lag corner [rad/s], > ``omega_l``.
        gamma : float
            Reset factor [-], in (-1, 1].

        Returns
        -------
        CgLp
            With ``omega_r`` from Eq. (21), ``D_R = omega_l/(omega_f - omega_l)``
            and ``k_c = (omega_f - omega_l)/omega_f`` (Eq. 18-20).

        Raises
        ------
        TypeError
            If an argument is not a real number.
        ValueError
            If a corner is not > 0, ``omega_f <= omega_l`` or ``gamma`` is outside (-1, 1].
        """
        wl = positive_scalar(omega_l, "omega_l")
        wf = positive_scalar(omega_f, "omega_f")
        if wf <= wl:
            raise ValueError(f"omega_f must be > omega_l; got omega_f={wf!r}, omega_l={wl!r}")
        g = _check_gamma(gamma)
        return cls(wl, wf, g, cglp_omega_r(wl, g), wl / (wf - wl), (wf - wl) / wf)  # Eq. 18-21

    @property
    def reset_element(self) -> ResetElement:
        """The PFORE with its feedthrough ``D_R`` (paper Eq. 18)."""
        return pfore(self.omega_r, self.D_R, self.gamma)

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
        """n-th HOSIDF of the whole CgLp, ``H_n(omega) k_c C_l(j n omega)``.

        Parameters
        ----------
        omega : array_like
            Input angular frequencies [rad/s], finite and > 0; any shape.
        n : int
            Harmonic order [-], >= 1.
        shaping : control.LTI, optional
            Shaping filter ``C_s(s)`` in the reset-trigger path.

        Returns
        -------
        ndarray of complex
            The shape of ``omega`` [-].

        Raises
        ------
        ValueError
            As :func:`resetlab.hosidf.hosidf`.
        """
        h = hosidf(self.reset_element, omega, n=n, shaping=shaping)
        return h * evaluate(self.linear_part, n * np.asarray(omega, dtype=float))

    def phase_crossing(self, phase: float, omega: ArrayLike, shaping: ct.LTI | None = None
                       ) -> float:
        """First frequency on ``omega`` where the first-harmonic phase equals ``phase``.

        The bracket found on the grid is refined by Brent's method
        (:func:`resetlab.margins.first_crossing`): where a CgLp designed for a lead at a
        crossover has that lead (its design crossover).

        Parameters
        ----------
        phase : float
            The phase looked for [rad].
        omega : array_like
            Increasing frequencies searched [rad/s].
        shaping : control.LTI, optional
            Shaping filter ``C_s(s)`` in the reset-trigger path.

        Returns
        -------
        float
            The frequency [rad/s].

        Raises
        ------
        ValueError
            If the phase does not reach ``phase`` on ``omega``, or ``omega`` is not a valid grid.

        Examples
        --------
        >>> import numpy as np
        >>> from resetlab import design_cglp
        >>> cg = design_cglp(np.deg2rad(20.0), 2000.0, 1000.0, gamma=0.0)
        >>> round(cg.phase_crossing(np.deg2rad(20.0), np.geomspace(500.0, 5000.0, 200)), 3)
        2000.0
        """
        w = as_frequencies(omega, "omega")
        lead = finite_scalar(phase, "phase")
        x = first_crossing(lambda v: np.angle(self.hosidf(v, 1, shaping)), w, level=lead)
        if x is None:
            raise ValueError(f"the first-harmonic phase never reaches {np.rad2deg(lead):.3f} "
                             f"deg on omega in [{w[0]:.4g}, {w[-1]:.4g}] rad/s")
        return x

    def phase_lead_peak(self, omega: ArrayLike, shaping: ct.LTI | None = None
                        ) -> tuple[float, float]:
        """The largest first-harmonic phase lead on ``omega``, and where (grid points).

        Parameters
        ----------
        omega : array_like
            Frequencies [rad/s].
        shaping : control.LTI, optional
            Shaping filter ``C_s(s)`` in the reset-trigger path.

        Returns
        -------
        (float, float)
            The grid frequency of the largest phase [rad/s] and that phase [rad].

        Raises
        ------
        ValueError
            If ``omega`` is not a valid grid.

        Examples
        --------
        >>> import numpy as np
        >>> from resetlab import design_cglp
        >>> cg = design_cglp(np.deg2rad(20.0), 2000.0, 1000.0, gamma=0.0)
        >>> w_peak, lead = cg.phase_lead_peak(np.geomspace(100.0, 1e5, 400))
        >>> bool(np.rad2deg(lead) > 20.0)
        True
        """
        w = as_frequencies(omega, "omega")
        ph = np.angle(self.hosidf(w, 1, shaping))
        i = int(np.argmax(ph))
        return float(w.flat[i]), float(ph.flat[i])


def design_cglp(phase_lead: float, omega_c: float, omega_l: float, gamma: float,
                shaping: ct.LTI | None = None) -> CgLp:
    """CgLp with first-harmonic phase ``phase_lead`` at ``omega_c``, given ``omega_l``.

    Solves for ``omega_f`` in closed form (see Notes): with ``a + jb`` the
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
        Reset factor [-], in (-1, 1].
    shaping : control.LTI, optional
        Shaping filter in the reset-trigger path.

    Returns
    -------
    CgLp
        The design with the larger admissible ``omega_f``.

    Raises
    ------
    TypeError
        If an argument is not a real number, or ``shaping`` not a python-control LTI.
    ValueError
        If ``omega_c`` or ``omega_l`` is not > 0, ``gamma`` is outside (-1, 1],
        or no ``omega_f > omega_l`` reaches ``phase_lead`` at ``omega_c``.

    Notes
    -----
    Uses paper Eq. (17)-(21) for the CgLp and Eq. (6) for the first harmonic.
    The CgLp's first harmonic at ``omega_c`` is ``(a + jb + D_R) k_c C_l(j omega_c)``
    with ``D_R = omega_l/(omega_f - omega_l)``; its phase is ``phase_lead`` where
    ``k1 omega_f^2 + k2 omega_f + k3 = 0`` with ``k1 = a Q - b``,
    ``k2 = b omega_c Q + b omega_l + a omega_c - (a - 1) omega_l Q`` and
    ``k3 = -omega_c omega_l (b Q + a - 1)``; each real root above ``omega_l`` is
    checked against the requested phase (the tangent also admits ``phase_lead + pi``).

    Examples
    --------
    A 20 deg lead at 200 rad/s with the lead corner at 100 rad/s:

    >>> import numpy as np
    >>> from resetlab import design_cglp
    >>> cg = design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> round(float(cg.omega_f), 3)
    451.702
    >>> round(float(np.rad2deg(np.angle(cg.hosidf([200.0], 1)[0]))), 9)
    20.0
    >>> design_cglp(np.deg2rad(60.0), 200.0, 100.0, gamma=0.0)
    Traceback (most recent call last):
    ...
    ValueError: phase_lead=1.04... rad (60.000 deg) is not reachable at omega_c=200.0 rad/s ...
    """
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
