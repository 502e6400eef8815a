"""Frequency-domain stability test of a reset loop with a first-order reset element.

The loop is the general zero-crossing reset architecture: ``e = r - y`` passes
``C_pre``, then the reset element ``R`` (reset when its trigger ``C_s`` times its
input crosses zero) in parallel with a linear ``C_par``, then ``C_pos`` and the plant
``G_d`` (possibly closed by an inner damping loop). At each frequency of a grid the
test forms the "Nyquist stability vector" ``N = (N_x, N_y)`` from the loop's frequency
responses and certifies the generalised H_beta condition (quadratic stability) when
the angle ``theta_N`` of ``N`` stays inside one of two sectors: :func:`theta_n`
computes the angle, :func:`reset_stability` applies the condition.

Written by hand: python-control and scipy have no stability test for reset systems;
the frequency-domain H_beta test exists as a MATLAB toolbox only (TU Delft's
reset-control toolbox), and is implemented here from its mathematics (Hosseini and
HosseinNia, 2025 and 2026). It needs only frequency responses, so it works on
measured plant data as well as on models.

Assumptions (a sufficient condition, not a necessary one):

- one reset state (a first-order reset element: Clegg integrator, FORE, GFORE, the
  PFORE of a CgLp), reset at the zero crossings of its trigger, with an after-reset
  factor ``|gamma| <= 1`` (which the test itself does not involve);
- the base-linear closed loop (``R_bl`` in place of ``R``) is stable: checked
  elsewhere (:meth:`resetlab.loop.DualLoop.check_stable` for a model), passed to
  :func:`reset_stability` as ``base_linear_stable``;
- the condition is checked on the grid given only: it should run from well below the
  lowest dynamics to well beyond the crossover, dense enough to follow ``theta_N``. A
  single frequency is refused; given the base-linear open loop on the grid
  (``loop_gain`` of :func:`reset_stability`), a grid that does not reach an octave
  beyond the crossover of ``|L_bl|`` on either side is refused too, with the
  frequencies it must reach, rather than certified from the part of ``theta_N`` it
  happens to show.

Failing the test does not prove the loop unstable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_frequencies, describe, numeric_array
from .units import rad_to_deg

__all__ = ["theta_n", "ResetStability", "reset_stability", "BRANCH_LOW", "BRANCH_HIGH"]

#: The two sectors of the condition, as ``ResetStability.branch`` names them [rad].
BRANCH_LOW = "(-pi/2, pi)"
BRANCH_HIGH = "(0, 3pi/2)"

_LOWER = -0.5 * np.pi           # the branch of theta_N is [-pi/2, 3pi/2)
_UPPER = 1.5 * np.pi
_LAST = np.nextafter(_UPPER, 0.0)  # largest float inside the branch
#: ``N`` counts as zero (the angle undefined) below this fraction of ``|M1| (|M2| + |M3|)``:
#: a few rounding errors of the products that form it.
_ROUNDING = 64 * np.finfo(float).eps
#: With ``loop_gain``, the grid must reach this factor beyond the crossovers of ``|L_bl|``
#: (an octave) below the first and above the last: ``theta_N`` changes most around them.
_SPAN = 2.0


def _complex_values(value: ArrayLike, name: str, shape: tuple | None = None,
                    scalar: bool = True, like: str = "L") -> NDArray[np.complex128]:
    """``value`` as finite complex numbers: of any shape (not empty) if ``shape`` is None,
    else of ``shape`` (that of the argument ``like``) or (with ``scalar``) a scalar."""
    arr = numeric_array(value, name, "complex or real numbers", complex_ok=True)
    if shape is None and arr.size == 0:
        raise ValueError(f"{name} must hold at least one frequency; got an empty array")
    if shape is not None and arr.shape != shape and not (scalar and arr.ndim == 0):
        allowed = f"a scalar or of the shape of {like}" if scalar else f"of the shape of {like}"
        raise ValueError(f"{name} must be {allowed}, {shape}; got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if np.any(bad):
        i = tuple(int(j) for j in np.argwhere(bad)[0])
        raise ValueError(f"{name} must be finite; got {arr[i]!r} at index {i} "
                         f"({int(bad.sum())} bad value(s) of {arr.size})")
    return arr


def theta_n(L: ArrayLike, r_bl: ArrayLike, d_r: ArrayLike, c_par: ArrayLike,
            c_s: ArrayLike) -> NDArray[np.float64]:
    """Angle ``theta_N`` of the Nyquist stability vector of a reset loop [rad].

    With ``L = C_pre C_pos G_d``, all evaluated at the same frequencies:
    ``M1 = 1 + L (R_bl + C_par)``, ``M2 = L C_s (R_bl - D_R)``,
    ``M3 = (1 + L (C_par + D_R)) (R_bl - D_R)``, ``N_x = Re(conj(M1) M2)``,
    ``N_y = Re(conj(M1) M3)`` and ``theta_N = atan2(N_y, N_x)`` on the branch
    ``[-pi/2, 3pi/2)``.

    Parameters
    ----------
    L : array_like of complex
        ``C_pre(j omega) C_pos(j omega) G_d(j omega)`` [-], finite, any shape (at least
        one value): the loop around the reset element without it.
    r_bl : array_like of complex
        Base-linear reset element ``R_bl(j omega) = C_R (j omega - A_R)^-1 B_R + D_R``
        [-], including its feedthrough; the shape of ``L``.
    d_r : complex or array_like of complex
        Feedthrough ``D_R`` of the reset element [-] (a scalar, or the shape of ``L``).
    c_par : complex or array_like of complex
        Linear controller in parallel with the reset element, ``C_par(j omega)`` [-]
        (0 if none; a scalar or the shape of ``L``).
    c_s : complex or array_like of complex
        Shaping filter in the reset trigger, ``C_s(j omega)`` [-] (1 if none; a scalar
        or the shape of ``L``).

    Returns
    -------
    ndarray of float
        ``theta_N`` [rad] in ``[-pi/2, 3pi/2)``, the shape of ``L``.

    Raises
    ------
    TypeError
        If an argument is not numeric.
    ValueError
        If an argument is empty, not finite or of another shape than ``L`` (scalars
        aside), ``N_x = N_y = 0`` to rounding at some frequency (the angle is
        undefined there: ``M1 = 0`` is a base-linear closed-loop pole on the
        imaginary axis), or the products that form ``N`` overflow double precision
        (responses of magnitude beyond about 1e60).

    See Also
    --------
    reset_stability : the condition on ``theta_N``.

    Notes
    -----
    The H_beta condition of a loop with a first-order reset element in frequency-domain
    form (the "Nyquist stability vector"), for the general architecture with ``C_pre``,
    ``C_par``, ``C_pos`` and a shaping filter ``C_s`` [Hosseini2025, Hosseini2026].
    ``M1`` is the base-linear return difference; ``N`` is unchanged in angle if the
    three ``M`` are multiplied by one complex number.

    References
    ----------
    .. [Hosseini2025] S. A. Hosseini and S. H. HosseinNia, "Frequency Domain Stability
       and Convergence Analysis for General Reset Control Systems Architecture",
       arXiv:2502.09309 (2025).
    .. [Hosseini2026] A. Hosseini and S. H. HosseinNia, "Stability Analysis of Control
       Systems with First-order Reset Elements, a Frequency-Domain Approach", IEEE
       Access 14 (2026) 88934-88943, doi:10.1109/ACCESS.2026.3702536.

    Examples
    --------
    A FORE ``1/(s + 10)`` on an integrating plant ``100/s``: ``N_y = 10/(100 + omega^2)
    > 0`` at every frequency, so ``theta_N`` stays in ``(0, pi)``:

    >>> import numpy as np
    >>> from resetlab.stability import theta_n
    >>> w = np.array([1.0, 10.0, 100.0])
    >>> th = theta_n(100.0 / (1j * w), 1.0 / (1j * w + 10.0), 0.0, 0.0, 1.0)
    >>> np.rad2deg(th).round(2).tolist()
    [0.06, 90.0, 174.23]
    """
    L = _complex_values(L, "L")
    shape = L.shape
    r_bl = _complex_values(r_bl, "r_bl", shape, scalar=False)
    d_r, c_par, c_s = (_complex_values(v, name, shape)
                       for v, name in ((d_r, "d_r"), (c_par, "c_par"), (c_s, "c_s")))
    with np.errstate(over="ignore", invalid="ignore"):  # huge responses: refused below
        r_0 = r_bl - d_r                                  # the reset part, without D_R
        m_1 = 1.0 + L * (r_bl + c_par)                    # [Hosseini2026]
        m_2 = L * c_s * r_0
        m_3 = (1.0 + L * (c_par + d_r)) * r_0
        n_x = np.real(np.conj(m_1) * m_2)
        n_y = np.real(np.conj(m_1) * m_3)
        scale = np.abs(m_1) * (np.abs(m_2) + np.abs(m_3))
    over = ~(np.isfinite(n_x) & np.isfinite(n_y) & np.isfinite(scale))
    if np.any(over):
        i = tuple(int(j) for j in np.argwhere(over)[0])
        raise ValueError(
            f"theta_N cannot be computed at index {i} of L: the products of the responses "
            f"overflow double precision (|L| = {abs(L[i]):.3g}, |r_bl| = "
            f"{abs(r_bl[i]):.3g}); {int(over.sum())} such "
            "frequency(ies): evaluate the loop nearer its dynamics")
    zero = np.hypot(n_x, n_y) <= _ROUNDING * scale
    if np.any(zero):
        i = tuple(int(j) for j in np.argwhere(zero)[0])
        raise ValueError(
            f"theta_N is undefined at index {i} of L: N_x = N_y = 0 to rounding "
            f"(|M1| = {abs(m_1[i]):.3g}, |M2| = {abs(m_2[i]):.3g}, |M3| = {abs(m_3[i]):.3g}; "
            f"M1 = 0 is a base-linear closed-loop pole on the imaginary axis); "
            f"{int(zero.sum())} such frequency(ies)")
    theta = np.arctan2(n_y, n_x)                      # (-pi, pi]
    # (-pi, -pi/2) -> (pi, 3pi/2), as the opposite vector's angle plus pi (no 2 pi rounding)
    theta = np.where(theta < _LOWER, np.arctan2(-n_y, -n_x) + np.pi, theta)
    return np.minimum(theta, _LAST)


@dataclass(frozen=True)
class ResetStability:
    """Verdict of the frequency-domain reset stability test on one grid.

    Returned by :func:`reset_stability`. The arrays are read-only.

    Attributes
    ----------
    omega : ndarray
        Angular frequencies of the test [rad/s].
    theta : ndarray
        ``theta_N`` at ``omega`` [rad], on the branch ``[-pi/2, 3pi/2)``.
    theta_min, theta_max : float
        Smallest and largest ``theta_N`` [rad].
    spread : float
        ``theta_max - theta_min`` [rad]; the condition needs ``spread < pi``.
    certified : bool
        The angle condition holds and ``base_linear_stable`` is not False.
    branch : str
        The sector holding every ``theta_N``: :data:`BRANCH_LOW` ``"(-pi/2, pi)"``,
        :data:`BRANCH_HIGH` ``"(0, 3pi/2)"``, both joined by ``" and "`` when every
        angle is in ``(0, pi)``, or ``""`` if neither (whatever the spread).
    base_linear_stable : bool or None
        Whether the base-linear closed loop is stable, as given; None when it was not
        checked (measured data): the verdict is then on the angle condition alone.
    reason : str
        One sentence saying why the loop is or is not certified (angles in degrees).
    """

    omega: NDArray[np.float64]
    theta: NDArray[np.float64]
    theta_min: float
    theta_max: float
    spread: float
    certified: bool
    branch: str
    base_linear_stable: bool | None
    reason: str

    @property
    def theta_deg(self) -> NDArray[np.float64]:
        """``theta_N`` in degrees [deg], for plots and tables."""
        return rad_to_deg(self.theta)


def _branch(theta: NDArray[np.float64]) -> str:
    """The sectors of the condition that hold every angle of ``theta``."""
    held = [name for name, lo, hi in ((BRANCH_LOW, _LOWER, np.pi), (BRANCH_HIGH, 0.0, _UPPER))
            if np.all((theta > lo) & (theta < hi))]
    return " and ".join(held)


def _reason(w: NDArray, theta: NDArray, narrow: bool, branch: str, stable: bool | None
            ) -> str:
    """The verdict in one sentence, the angles in degrees (``narrow``: spread < pi)."""
    lo, hi = int(np.argmin(theta)), int(np.argmax(theta))
    spread = float(rad_to_deg(theta[hi] - theta[lo]))
    where = (f"theta_N from {float(rad_to_deg(theta[lo])):.1f} deg (at {w[lo]:.4g} rad/s) "
             f"to {float(rad_to_deg(theta[hi])):.1f} deg (at {w[hi]:.4g} rad/s)")
    if stable is False:
        holds = "holds" if narrow and branch else "does not hold either"
        return ("not certified: the base-linear closed loop is unstable "
                f"(the angle condition {holds})")
    if not narrow:
        return f"not certified: {where} spreads over {spread:.1f} deg, not less than 180 deg"
    if not branch:
        return (f"not certified: {where} leaves both sectors (-90, 180) deg and "
                f"(0, 270) deg")
    sectors = branch.replace("-pi/2", "-90").replace("3pi/2", "270").replace("pi", "180")
    verdict = f"certified: {where}, spread {spread:.1f} deg < 180 deg, inside {sectors} deg"
    if stable is None:
        return verdict + ("; the base-linear closed loop was not checked (the verdict is "
                          "on the angle condition alone)")
    return verdict + "; base-linear closed loop stable"


def reset_stability(omega: ArrayLike, theta: ArrayLike,
                    base_linear_stable: bool | None = None, *,
                    loop_gain: ArrayLike | None = None) -> ResetStability:
    """Apply the frequency-domain H_beta condition to ``theta_N`` on a grid.

    Certified when ``max(theta) - min(theta) < pi`` and every ``theta`` lies in
    ``(-pi/2, pi)`` or every ``theta`` lies in ``(0, 3pi/2)``, and the base-linear
    closed loop is not known to be unstable.

    Parameters
    ----------
    omega : array_like, 1-D
        Angular frequencies [rad/s], finite and > 0, at least 2, from well below the
        loop's dynamics to well beyond its crossover (any order).
    theta : array_like, 1-D
        ``theta_N`` at ``omega`` [rad] on the branch ``[-pi/2, 3pi/2)``, as
        :func:`theta_n` returns it; same length as ``omega``.
    base_linear_stable : bool or None
        Whether the base-linear closed loop is stable; None if not checked (e.g. a
        measured plant), in which case the verdict is on the angle condition alone.
    loop_gain : array_like of complex, optional
        The base-linear open loop ``L_bl = L (R_bl + C_par)`` at ``omega`` [-] (e.g.
        :meth:`resetlab.loop.ResetLoop.base_linear_open_loop`), finite and non-zero,
        or its magnitude. Given, the grid must span its crossover: reach from at most
        half the first frequency where ``|L_bl|`` crosses 1 to at least twice the
        last; a grid that does not is refused with the frequencies it must reach.

    Returns
    -------
    ResetStability
        The angles, their extremes and spread, the verdict, the sector that holds the
        angles and a reason.

    Raises
    ------
    TypeError
        If ``omega`` or ``theta`` is not real numbers, or ``base_linear_stable`` is
        not a bool or None.
    ValueError
        If ``omega`` holds a value that is not finite or not > 0 or fewer than 2
        frequencies (one frequency shows nothing of ``theta_N`` over frequency), an
        array is not 1-D, the lengths differ, ``theta`` is not finite or leaves
        ``[-pi/2, 3pi/2)``, or (with ``loop_gain``) ``loop_gain`` is not finite and
        non-zero of the shape of ``omega``, or the grid does not span the crossover
        of ``|L_bl|`` (the message says which frequencies it must reach).

    Notes
    -----
    A sufficient condition for quadratic stability of the reset loop with a
    first-order reset element and zero-crossing resets [Hosseini2026]; see the
    module's docstring for its assumptions. Failing it proves nothing.

    References
    ----------
    .. [Hosseini2026] A. Hosseini and S. H. HosseinNia, "Stability Analysis of Control
       Systems with First-order Reset Elements, a Frequency-Domain Approach", IEEE
       Access 14 (2026) 88934-88943, doi:10.1109/ACCESS.2026.3702536.

    Examples
    --------
    A FORE ``1/(s + 10)`` on an integrating plant ``100/s`` (its base-linear closed
    loop ``s^2 + 10 s + 100`` is stable):

    >>> import numpy as np
    >>> from resetlab.stability import reset_stability, theta_n
    >>> w = np.geomspace(0.01, 1e4, 500)
    >>> th = theta_n(100.0 / (1j * w), 1.0 / (1j * w + 10.0), 0.0, 0.0, 1.0)
    >>> res = reset_stability(w, th, base_linear_stable=True)
    >>> res.certified, res.branch
    (True, '(-pi/2, pi) and (0, 3pi/2)')
    >>> round(float(res.theta_deg.min()), 1), round(float(res.theta_deg.max()), 1)
    (0.0, 174.3)

    (``theta_N`` rises from 0 towards ``pi - atan(10/100)`` = 174.3 deg, the spread stays
    below 180 deg.) Given the base-linear open loop, a grid that stops short of its
    crossover near 7.9 rad/s gets no verdict:

    >>> w = np.geomspace(0.01, 1.0, 50)
    >>> L_bl = 100.0 / (1j * w) / (1j * w + 10.0)
    >>> th = theta_n(100.0 / (1j * w), 1.0 / (1j * w + 10.0), 0.0, 0.0, 1.0)
    >>> reset_stability(w, th, True, loop_gain=L_bl)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: omega spans 0.01-1 rad/s, where |L_bl| stays above 1 (... at 1 rad/s): ...
    """
    w = as_frequencies(omega)
    th = _angles(theta, w.shape)
    if w.size < 2:
        raise ValueError(f"omega must hold at least 2 frequencies; got {describe(omega)}: the "
                         "verdict depends on theta_N over frequency, from well below the "
                         "loop's dynamics to well beyond its crossover")
    if loop_gain is not None:
        _check_span(w, np.abs(_complex_values(loop_gain, "loop_gain", w.shape, scalar=False,
                                              like="omega")))
    if not (base_linear_stable is None or isinstance(base_linear_stable, bool | np.bool_)):
        raise TypeError(f"base_linear_stable must be True, False or None (not checked); "
                        f"got {describe(base_linear_stable)}")
    stable = None if base_linear_stable is None else bool(base_linear_stable)
    lo, hi = float(th.min()), float(th.max())
    narrow, branch = hi - lo < np.pi, _branch(th)
    certified = narrow and bool(branch) and stable is not False
    w, th = w.copy(), th.copy()
    for arr in (w, th):
        arr.setflags(write=False)
    return ResetStability(w, th, lo, hi, hi - lo, bool(certified), branch, stable,
                          _reason(w, th, narrow, branch, stable))


def _check_span(w: NDArray[np.float64], gain: NDArray[np.float64]) -> None:
    """Refuse a grid that does not reach an octave beyond the crossovers of ``gain = |L_bl|``.

    Where the grid holds no crossover, the message estimates it by extending ``log|L_bl|``
    with its slope at the grid's end (a guess for the message only, not for the verdict).
    """
    if np.any(gain == 0):
        i = int(np.flatnonzero(gain == 0)[0])
        raise ValueError(f"loop_gain must be non-zero; got 0 at index {i}")
    order = np.argsort(w, kind="stable")
    w, x, y = w[order], np.log(w[order]), np.log(gain[order])
    spans = f"omega spans {w[0]:.4g}-{w[-1]:.4g} rad/s"
    cross = np.flatnonzero((y[1:] >= 0) != (y[:-1] >= 0))
    if cross.size:
        at = np.exp(x[cross] - y[cross] * (x[cross + 1] - x[cross]) / (y[cross + 1] - y[cross]))
        low, high = float(at[0]), float(at[-1])
        missing = []
        if w[0] > low / _SPAN * (1 + 1e-9):
            missing.append(f"down to {low / _SPAN:.3g} rad/s or below")
        if w[-1] < high * _SPAN * (1 - 1e-9):
            missing.append(f"up to {high * _SPAN:.3g} rad/s or beyond")
        if missing:
            near = f"{low:.4g} rad/s" if low == high else f"{low:.4g}-{high:.4g} rad/s"
            raise ValueError(
                f"{spans}, which does not reach an octave beyond the loop's crossover near "
                f"{near} (where |L_bl| crosses 1): extend omega {' and '.join(missing)}; the "
                "verdict depends on theta_N on both sides of the crossover")
        return
    above = bool(y[0] > 0)
    i, j = (-1, -2) if above else (0, 1)  # the grid's end the crossover lies beyond, and next
    with np.errstate(all="ignore"):  # a repeated end frequency: no slope, no estimate
        slope = float(np.nan_to_num((y[i] - y[j]) / (x[i] - x[j]), nan=0.0, posinf=0.0,
                                    neginf=0.0))  # of log|L_bl| over log omega there
    where = f"{float(np.exp(y[i])):.3g} at {w[i]:.4g} rad/s"
    if slope < 0:
        guess = float(np.exp(x[i] - y[i] / slope))
        beyond = (f"up to {guess * _SPAN:.3g} rad/s or beyond" if above
                  else f"down to {guess / _SPAN:.3g} rad/s or below")
        raise ValueError(
            f"{spans}, where |L_bl| stays {'above' if above else 'below'} 1 ({where}): it "
            f"does not reach the loop's crossover, near {guess:.3g} rad/s by the slope of "
            f"|L_bl| there: extend omega {beyond}; the verdict depends on theta_N on both "
            "sides of the crossover")
    trend = "fall towards high" if above else "rise towards low"
    raise ValueError(
        f"{spans}, where |L_bl| stays {'above' if above else 'below'} 1 ({where}) and does "
        f"not {trend} frequency: the grid does not reach the loop's crossover, and the loop "
        "may have none; extend omega until |L_bl| crosses 1 (the test needs a grid that "
        "spans the crossover)")


def _angles(theta: ArrayLike, shape: tuple) -> NDArray[np.float64]:
    """``theta`` as finite floats of ``shape`` (1-D) on the branch ``[-pi/2, 3pi/2)``."""
    arr = numeric_array(theta, "theta", "real numbers [rad]")
    if len(shape) != 1:
        raise ValueError(f"omega must be 1-D; got shape {shape}")
    if arr.shape != shape:
        raise ValueError(f"theta must have the shape of omega, {shape}; got shape {arr.shape}")
    bad = ~np.isfinite(arr) | (arr < _LOWER) | (arr >= _UPPER)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"theta must be finite and in [-pi/2, 3pi/2) [rad] (as theta_n "
                         f"returns it); got {arr[i]!r} at index {i} "
                         f"({int(bad.sum())} bad value(s) of {arr.size})")
    return arr
