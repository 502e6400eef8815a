"""Design by optimisation: a shaping filter with a phase peak, and a loop tuned to its bounds.

:func:`design_shaping_max_phase` designs the reset-trigger shaping filter
``C_s(s) = A(s/omega_r)/B(s/omega_r)`` whose phase has a local maximum, as
high as a bound allows, at a chosen frequency, under the shaping-filter
constraints of A. Hosseini's thesis (TU Delft, 2026) and the TU Delft
reset-control toolbox (``design_Cs_maxPhase``). Here SLSQP from scipy, started
from many seeded points, takes the place of the toolbox's fmincon.

:func:`tune_loop` maximises the crossover ``omega_b`` of any loop with a gain
(the paper's Sec. IV-A procedure, made general): for fixed parameters the
largest gain meeting the PM and GM bounds comes from
:func:`resetlab.margins.max_admissible_gain`, and extra parameters are
searched with Nelder-Mead in log coordinates. The reproduction suite's ``tune_case``
is this function on the paper's cases.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares, minimize

from ._validate import as_frequencies, count, describe, finite_scalar, positive_scalar
from .margins import LoopMargins, crossover, max_admissible_gain
from .units import mag_to_db, rad_to_deg

__all__ = ["ShapingDesign", "design_shaping_max_phase", "shaping_constraints", "TunedLoop",
           "tune_loop"]

_ZETA_MAX = 100.0  # a section with this ratio is two real roots 4e4 apart
_SPAN_DECADES = 3.0  # natural frequencies within this many decades beyond omega_r, omega_peak
_BAND_DECADES = 0.6  # the phase must not exceed its peak within this band around omega_peak
_BAND_POINTS = 12  # samples of the band on each side
_CURVATURE_MIN = 1e-6  # d^2 phase / d(ln omega)^2 <= -this at the peak [rad]
_FEASIBLE = 1e-6  # largest scaled constraint residual of a feasible design
_ORDER_MAX = 8
_STEP = math.sqrt(np.finfo(float).eps)  # SLSQP's finite-difference step


# -- shaping filter ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ShapingDesign:
    """A shaping filter ``C_s`` designed by :func:`design_shaping_max_phase`.

    Compared by identity (it holds arrays); the arrays are read-only.

    Attributes
    ----------
    filter : control.TransferFunction
        ``C_s(s) = A(s/omega_r)/B(s/omega_r)``, stable and minimum-phase.
    a, b : ndarray
        Coefficients of ``A(x)`` and ``B(x)``, ascending in ``x = s/omega_r``,
        ``a[0] = b[0] = 1``.
    phase_at_peak : float
        Phase of ``C_s(j omega_peak)`` [rad].
    k_inf_achieved : float
        High-frequency gain ``a[-1]/b[-1]`` [-].
    feasible : bool
        True if every constraint holds to a scaled residual below 1e-6.
    constraint_residual : float
        The largest scaled residual (equality error or inequality violation) [-].
    omega_r : float
        Corner of the reset element the filter is designed for [rad/s].
    omega_peak : float
        Frequency of the phase peak asked for [rad/s].
    residuals : dict
        Each constraint's scaled residual: ``Eq_1`` .. ``Eq_p``, ``k_inf`` (log
        ratio), ``slope`` (d phase/d ln omega at the peak [rad]), and the
        violations ``phase_max``, ``band`` and ``curvature`` [rad] (0 when met).
    """

    filter: ct.TransferFunction
    a: NDArray[np.float64]
    b: NDArray[np.float64]
    phase_at_peak: float
    k_inf_achieved: float
    feasible: bool
    constraint_residual: float
    omega_r: float
    omega_peak: float
    residuals: dict[str, float] = field(default_factory=dict)


# compiled on first use (and cached on disk): importing the library compiles nothing
@numba.njit(cache=True, nogil=True, error_model="numpy")
def _sections_polynomial(theta, first, order, poly):  # pragma: no cover - compiled
    """Ascending coefficients (``order + 1``, into ``poly``) of the product of the sections
    whose log coordinates are ``theta[first:first + order]``: ``[ln w_1], ln w_q, ln zeta_q,
    ...``, the first-order section ``1 + x/w_1`` (an odd order has one), then the second-order
    sections ``1 + 2 zeta_q x/w_q + x^2/w_q^2``."""
    poly[:] = 0.0
    poly[0] = 1.0
    deg = 0
    j = first
    if order % 2:
        c = 1.0 / math.exp(theta[j])
        j += 1
        poly[1] += c * poly[0]
        deg = 1
    for _ in range(order // 2):
        w = math.exp(theta[j])
        c1 = 2.0 * math.exp(theta[j + 1]) / w
        c2 = 1.0 / (w * w)
        j += 2
        for k in range(deg + 2, 1, -1):
            poly[k] += c1 * poly[k - 1] + c2 * poly[k - 2]
        poly[1] += c1 * poly[0]
        deg += 2


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _sections_phase(theta, first, order, v, ph, d1, d2):  # pragma: no cover - compiled
    """The phase of the product of the sections of :func:`_sections_polynomial` at ``x = j v``
    [rad], continuous from ``v = 0``, and its first and second derivatives in ``ln v``, added
    into ``ph``, ``d1`` and ``d2`` (one per ``v``)."""
    j = first
    if order % 2:  # angle of 1 + j u
        w = math.exp(theta[j])
        j += 1
        for i in range(v.size):
            u = v[i] / w
            ph[i] += math.atan(u)
            d1[i] += u / (1.0 + u * u)
            d2[i] += u * (1.0 - u * u) / (1.0 + u * u) ** 2
    for _ in range(order // 2):  # angle of 1 - u^2 + 2 j zeta u, in (0, pi)
        w = math.exp(theta[j])
        z = math.exp(theta[j + 1])
        j += 2
        for i in range(v.size):
            u = v[i] / w
            uu = u * u
            den = (1.0 - uu) ** 2 + 4.0 * z * z * uu
            num = 2.0 * z * u * (1.0 + uu)
            ph[i] += math.atan2(2.0 * z * u, 1.0 - uu)
            d1[i] += num / den
            d2[i] += (2.0 * z * u * (1.0 + 3.0 * uu) * den
                      - num * (-4.0 * uu * (1.0 - uu) + 8.0 * z * z * uu)) / den ** 2


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _eq_residuals(a, b, out):  # pragma: no cover - compiled
    """``Eq_m`` on ``A(x) B(-x)`` into ``out`` (``m = 1..p``), each over the magnitudes of the
    products it adds (``a`` and ``b`` ascending, of one degree ``p``)."""
    order = a.size - 1
    c = np.zeros(2 * order + 1)  # c_j = sum_{k+l=j} a_k b_l (-1)^l
    size = np.zeros(2 * order + 1)
    for k in range(order + 1):
        for m in range(order + 1):
            c[k + m] += a[k] * (b[m] if m % 2 == 0 else -b[m])
            size[k + m] += abs(a[k]) * abs(b[m])
    for m in range(order):
        out[m] = (c[2 * m] + c[2 * m + 1]) / (size[2 * m] + size[2 * m + 1])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _shaping_values(theta, order, v, k_inf, phase_max, out):  # pragma: no cover - compiled
    """The values of :class:`_ShapingProblem` at ``theta`` into ``out``: the phase at the
    peak, then the equalities (``Eq_1..Eq_p``, ``ln(a_p/(b_p k_inf))``, the slope at the
    peak), then the inequalities (``phase_max - phase``, the peak minus the phase on the
    band, ``-curvature - _CURVATURE_MIN``)."""
    n = v.size
    a = np.empty(order + 1)
    b = np.empty(order + 1)
    _sections_polynomial(theta, 0, order, a)
    _sections_polynomial(theta, order, order, b)
    pa = np.zeros((3, n))
    pb = np.zeros((3, n))
    _sections_phase(theta, 0, order, v, pa[0], pa[1], pa[2])
    _sections_phase(theta, order, order, v, pb[0], pb[1], pb[2])
    peak = pa[0, 0] - pb[0, 0]
    out[0] = peak
    _eq_residuals(a, b, out[1:1 + order])
    out[1 + order] = math.log(a[order] / b[order] / k_inf)
    out[2 + order] = pa[1, 0] - pb[1, 0]
    out[3 + order] = phase_max - peak
    for i in range(1, n):
        out[3 + order + i] = peak - (pa[0, i] - pb[0, i])
    out[3 + order + n] = -(pa[2, 0] - pb[2, 0]) - _CURVATURE_MIN


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _shaping_jacobian(theta, hi, step, order, v, k_inf, phase_max, f0,
                      jac):  # pragma: no cover - compiled
    """Forward differences of :func:`_shaping_values` at ``theta`` (values ``f0``) into
    ``jac`` (one column per coordinate), each step ``step`` or, where that would pass the
    upper bound ``hi``, ``-step``: SLSQP's own finite differences."""
    x = theta.copy()
    f = np.empty(f0.size)
    for i in range(theta.size):
        x[i] = theta[i] + (step if theta[i] + step <= hi[i] else -step)
        _shaping_values(x, order, v, k_inf, phase_max, f)
        dx = x[i] - theta[i]
        for r in range(f0.size):
            jac[r, i] = (f[r] - f0[r]) / dx
        x[i] = theta[i]


def shaping_constraints(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Scaled residuals of the shaping-filter constraints ``Eq_m``, ``m = 1..p``.

    ``Eq_m = c_{2m-2} + c_{2m-1}`` on the coefficients ``c_j`` of
    ``A(x) B(-x) = sum_j c_j x^j``, each divided by the sum of the magnitudes
    of the products ``a_k b_l`` it adds (so it is a relative cancellation).

    Parameters
    ----------
    a, b : array_like
        Ascending coefficients of ``A(x)`` and ``B(x)`` [-], of one degree ``p >= 1``,
        ``a[0] = b[0] = 1`` for a shaping filter.

    Returns
    -------
    ndarray
        The ``p`` scaled residuals [-]; all zero for a shaping filter that meets them.

    Raises
    ------
    ValueError
        If ``a`` and ``b`` are not finite 1-D arrays of one length >= 2.

    Examples
    --------
    ``A = 1 + 2x, B = 1 + 3x`` meets ``Eq_1`` (``c_0 + c_1 = 1 + (2 - 3) = 0``):

    >>> from resetlab.design import shaping_constraints
    >>> shaping_constraints([1.0, 2.0], [1.0, 3.0]).tolist()
    [0.0]
    """
    a, b = (np.asarray(c, dtype=float) for c in (a, b))
    if a.ndim != 1 or a.shape != b.shape or a.size < 2 or not np.all(np.isfinite(a + b)):
        raise ValueError(f"a and b must be finite 1-D coefficient arrays of one length >= 2; "
                         f"got {describe(a)} and {describe(b)}")
    out = np.empty(a.size - 1)
    _eq_residuals(np.ascontiguousarray(a), np.ascontiguousarray(b), out)
    return out


class _ShapingProblem:
    """The optimisation of :func:`design_shaping_max_phase` in ``x = s/omega_r`` units.

    Coordinates ``theta``: A's sections then B's (see :func:`_sections_polynomial`).
    :meth:`evaluate` gives the phase at the peak, the equalities (``Eq_1..Eq_p``,
    ``ln(a_p/(b_p k_inf))``, the slope at the peak) and the inequalities (``>= 0`` when met:
    ``phase_max - phase``, the peak minus the phase on the band, ``-curvature -
    _CURVATURE_MIN``), and :meth:`jacobian` their forward differences, both compiled
    (:func:`_shaping_values`) and remembered for the
    last points (SLSQP asks for the objective and both constraint sets at the same points).
    """

    def __init__(self, k_inf: float, order: int, v_peak: float, phase_max: float,
                 zeta_min: float) -> None:
        self.k_inf, self.order, self.v_peak, self.phase_max = k_inf, order, v_peak, phase_max
        self.zeta_min = zeta_min
        side = np.geomspace(10.0 ** (-_BAND_DECADES), 1.0, _BAND_POINTS + 1)[:-1]
        self.v = v_peak * np.concatenate([[1.0], side, 1.0 / side[::-1]])
        self.size = 4 + order + self.v.size  # the phase, p + 2 equalities, the inequalities
        self._values: dict[bytes, NDArray] = {}
        self._jacobians: dict[bytes, NDArray] = {}

    def polynomials(self, theta: NDArray) -> tuple[NDArray, NDArray]:
        x = np.ascontiguousarray(theta, dtype=float)
        a, b = np.empty(self.order + 1), np.empty(self.order + 1)
        _sections_polynomial(x, 0, self.order, a)
        _sections_polynomial(x, self.order, self.order, b)
        return a, b

    def _vector(self, theta: NDArray) -> tuple[bytes, NDArray]:
        x = np.ascontiguousarray(theta, dtype=float)
        return x.tobytes(), x

    def _values_at(self, key: bytes, x: NDArray) -> NDArray:
        if key not in self._values:
            if len(self._values) > 64:
                self._values.clear()
            f = np.empty(self.size)
            _shaping_values(x, self.order, self.v, self.k_inf, self.phase_max, f)
            self._values[key] = f
        return self._values[key]

    def _split_values(self, f: NDArray) -> tuple:
        p = self.order
        return f[0], f[1:p + 3], f[p + 3:]

    def evaluate(self, theta: NDArray) -> tuple[float, NDArray, NDArray]:
        ph, eq, ineq = self._split_values(self._values_at(*self._vector(theta)))
        return float(ph), eq, ineq

    def jacobian(self, theta: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Gradient of the phase at the peak and Jacobians of the equalities and inequalities,
        by forward differences of step ``sqrt(eps)`` (SLSQP's), backward at the upper bound."""
        key, x = self._vector(theta)
        if key not in self._jacobians:
            if len(self._jacobians) > 64:
                self._jacobians.clear()
            jac = np.empty((self.size, x.size))
            _shaping_jacobian(x, self.bounds()[1], _STEP, self.order, self.v, self.k_inf,
                              self.phase_max, self._values_at(key, x), jac)
            self._jacobians[key] = jac
        return self._split_values(self._jacobians[key])

    def violations(self, theta: NDArray) -> NDArray[np.float64]:
        """Equality errors and inequality violations (0 where met) [-, rad]."""
        _, eq, ineq = self.evaluate(theta)
        return np.concatenate([eq, np.minimum(ineq, 0.0)])

    def violations_jacobian(self, theta: NDArray) -> NDArray[np.float64]:
        """Jacobian of :meth:`violations` (an inequality's rows zero where it holds)."""
        _, eq, ineq = self.evaluate(theta)
        _, d_eq, d_ineq = self.jacobian(theta)
        return np.vstack([d_eq, np.where((ineq < 0.0)[:, None], d_ineq, 0.0)])

    def worst(self, theta: NDArray) -> float:
        """The largest scaled residual at ``theta`` (inf if it cannot be evaluated)."""
        with np.errstate(all="ignore"):
            r = np.abs(self.violations(theta))
        return float(r.max()) if np.all(np.isfinite(r)) else math.inf

    def residuals(self, theta: NDArray) -> dict[str, float]:
        _, eq, ineq = self.evaluate(theta)
        viol = -np.minimum(ineq, 0.0)
        out = {f"Eq_{m + 1}": float(abs(r)) for m, r in enumerate(eq[:self.order])}
        return out | {"k_inf": float(abs(eq[-2])), "slope": float(abs(eq[-1])),
                      "phase_max": float(viol[0]), "band": float(viol[1:-1].max()),
                      "curvature": float(viol[-1])}

    def bounds(self) -> tuple[NDArray, NDArray]:
        lw = (math.log(min(1.0, self.v_peak)) - _SPAN_DECADES * math.log(10.0),
              math.log(max(1.0, self.v_peak)) + _SPAN_DECADES * math.log(10.0))
        return self._box(lw, (math.log(self.zeta_min), math.log(_ZETA_MAX)))

    def start(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """A random point: natural frequencies within a decade beyond omega_r and omega_peak,
        damping ratios log-uniform in [max(0.2, zeta_min), 5]."""
        lw = (math.log(min(1.0, self.v_peak) / 10.0), math.log(max(1.0, self.v_peak) * 10.0))
        return rng.uniform(*self._box(lw, (math.log(max(0.2, self.zeta_min)), math.log(5.0))))

    def _box(self, lw: tuple, lz: tuple) -> tuple[NDArray, NDArray]:
        one = [lw] * (self.order % 2) + [lw, lz] * (self.order // 2)
        lo, hi = np.array(one * 2).T
        return lo, hi


def _slsqp(fun: Callable, grad: Callable, problem: _ShapingProblem, theta0: NDArray,
           constraints: list, on_iterate: Callable | None = None) -> tuple[NDArray, bool]:
    """SLSQP on ``fun`` (gradient ``grad``) within the bounds; ``on_iterate(x)`` sees every
    iterate."""
    lo, hi = problem.bounds()
    with np.errstate(all="ignore"):  # trial points far out may overflow; they are rejected
        sol = minimize(fun, np.clip(theta0, lo, hi), jac=grad, method="SLSQP",
                       bounds=list(zip(lo, hi, strict=True)), constraints=constraints,
                       options={"maxiter": 200, "ftol": 1e-12}, callback=on_iterate)
    return np.clip(sol.x, lo, hi), bool(sol.success)


def _solve(problem: _ShapingProblem, theta0: NDArray) -> NDArray | None:
    """The highest feasible peak found from ``theta0`` (None if none was feasible).

    Least squares on the constraint residuals first comes near a feasible point (SLSQP
    from a random point mostly fails); SLSQP then maximises the phase at the peak. Its
    end point is kept if it is feasible, else its best feasible iterate: where the
    supremum needs a pole-zero cancellation (an order above the one that reaches it),
    SLSQP creeps towards it through feasible points to its iteration limit.
    """
    lo, hi = problem.bounds()
    with np.errstate(all="ignore"):
        near = least_squares(problem.violations, np.clip(theta0, lo, hi),
                             jac=problem.violations_jacobian, bounds=(lo, hi), max_nfev=200)
    best: list = [None, -math.inf]

    def keep(x) -> None:
        x = np.clip(x, lo, hi)
        if problem.worst(x) < _FEASIBLE and problem.evaluate(x)[0] > best[1]:
            best[:] = [x.copy(), problem.evaluate(x)[0]]

    end, _ = _slsqp(lambda t: -problem.evaluate(t)[0], lambda t: -problem.jacobian(t)[0],
                    problem, near.x,
                    [{"type": "eq", "fun": lambda t: problem.evaluate(t)[1],
                      "jac": lambda t: problem.jacobian(t)[1]},
                     {"type": "ineq", "fun": lambda t: problem.evaluate(t)[2],
                      "jac": lambda t: problem.jacobian(t)[2]}], keep)
    return end if problem.worst(end) < _FEASIBLE else best[0]


def _nearest(problem: _ShapingProblem, theta0: NDArray) -> tuple[NDArray, bool]:
    """SLSQP from ``theta0``: a shaping filter (``Eq_m`` and ``k_inf`` met) with the least
    squared violation of the peak's conditions (slope, bound, band, curvature)."""
    p = problem.order

    def violation(t) -> float:
        r = problem.violations(t)
        return float(np.sum(r[p + 1:] ** 2))

    def gradient(t) -> NDArray:
        r = problem.violations(t)
        return 2.0 * r[p + 1:] @ problem.violations_jacobian(t)[p + 1:]

    return _slsqp(violation, gradient, problem, theta0,
                  [{"type": "eq", "fun": lambda t: problem.evaluate(t)[1][:p + 1],
                    "jac": lambda t: problem.jacobian(t)[1][:p + 1]}])


def _check_shaping_args(k_inf, omega_r, order, omega_peak, phase_max, starts, seed,
                        zeta_min) -> tuple:
    k = positive_scalar(k_inf, "k_inf", unit="-")
    wr = positive_scalar(omega_r, "omega_r")
    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or not (
            2 <= order <= _ORDER_MAX):
        raise ValueError(f"order must be an integer in 2..{_ORDER_MAX}; got {describe(order)}")
    wp = positive_scalar(omega_peak, "omega_peak")
    ph = finite_scalar(phase_max, "phase_max")
    if not -math.pi < ph < math.pi:
        raise ValueError(f"phase_max must be in (-pi, pi) [rad]; got {ph!r}")
    z = positive_scalar(zeta_min, "zeta_min", unit="-")
    if z > 1.0:
        raise ValueError(f"zeta_min must be in (0, 1]; got {z!r}")
    return (k, wr, int(order), wp, ph, count(starts, "starts"), count(seed, "seed", minimum=0),
            z)


def design_shaping_max_phase(k_inf: float, omega_r: float, order: int, omega_peak: float,
                             phase_max: float, *, starts: int = 30, seed: int = 0,
                             zeta_min: float = 0.05) -> ShapingDesign:
    """Shaping filter whose phase peaks at ``omega_peak``, as near ``phase_max`` as it can.

    Designs ``C_s(s) = A(x)/B(x)``, ``x = s/omega_r``, ``A`` and ``B`` of degree
    ``order`` with ``a_0 = b_0 = 1``, both with every root in the open left
    half-plane, such that

    * ``Eq_m``, ``m = 1..order``: ``c_{2m-2} + c_{2m-1} = 0`` on the
      coefficients of ``A(x) B(-x) = sum_j c_j x^j`` (see Notes);
    * ``a_p/b_p = k_inf`` (the gain at high frequency);
    * the phase of ``C_s(j omega)`` has a local maximum at ``omega_peak``:
      zero slope, negative curvature, nowhere higher within +-0.6 decades;
    * that peak is ``<= phase_max``, and as high as possible.

    Parameters
    ----------
    k_inf : float
        High-frequency gain ``C_s(j inf)`` [-], > 0.
    omega_r : float
        Corner of the reset element (e.g. a CgLp's PFORE, see
        :func:`resetlab.cglp.cglp_omega_r`) [rad/s], > 0.
    order : int
        Degree ``p`` of ``A`` and ``B``, 2..8.
    omega_peak : float
        Frequency of the phase peak [rad/s], > 0.
    phase_max : float
        Upper bound of the phase at the peak [rad], in (-pi, pi).
    starts : int
        Number of random starting points of the local searches, >= 1.
    seed : int
        Seed of ``numpy.random.default_rng`` for the starting points, >= 0.
    zeta_min : float
        Smallest damping ratio of a second-order section of ``A`` or ``B`` [-],
        in (0, 1]: how sharp the filter may be.

    Returns
    -------
    ShapingDesign
        The feasible design with the highest peak; if no start gives a feasible
        one, the nearest (``feasible`` False, its ``residuals`` saying which
        constraint fails and by how much).

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``k_inf``, ``omega_r`` or ``omega_peak`` is not finite and > 0,
        ``order`` is not an integer in 2..8, ``phase_max`` is outside
        (-pi, pi), ``starts`` is not an integer >= 1, ``seed`` not an integer
        >= 0, or ``zeta_min`` is outside (0, 1].
    RuntimeError
        If no local search converged at all.

    Notes
    -----
    ``A`` and ``B`` are products of sections ``1 + x/w`` and
    ``1 + 2 zeta x/w + x^2/w^2`` with ``w > 0`` and ``zeta >= zeta_min`` (any
    set of stable roots is such a product; ``zeta >= 1`` is two real roots),
    searched in ``ln w`` and ``ln zeta``, so every design is stable and
    minimum-phase by construction. From each of ``starts`` seeded points a
    least-squares pass on the constraint residuals comes near a feasible point
    (SLSQP from a random point mostly fails) and SLSQP (``scipy.optimize``)
    then maximises the peak. A design is feasible when its largest scaled
    residual (``Eq_m`` relative to the products it adds, ``ln`` of the
    ``k_inf`` ratio, the slope and the inequalities in rad) is below 1e-6.
    When no start ends feasible, each is instead refined to the shaping filter
    (``Eq_m`` and ``k_inf`` met) with the least squared violation of the peak's
    conditions, and the best of those is returned.

    The constraints ``Eq_m`` are those of A. Hosseini's thesis (TU Delft, 2026)
    and of the TU Delft reset-control toolbox (``design_Cs_maxPhase``). They
    are equivalent to ``A(x) B(-x) = (1 - x) Q(x^2) + (-1)^p a_p b_p x^{2p}``
    with ``Q`` a polynomial of degree ``p - 1``. As the coefficients are real,
    ``angle C_s(j omega) = angle A(jv) B(-jv)`` with ``v = omega/omega_r``,
    and ``A(jv) B(-jv) = (1 - jv) Q(-v^2) + a_p b_p v^{2p}``: but for the real
    term ``a_p b_p v^{2p}``, the phase of ``C_s`` is that of ``1 - jv``, the
    lag ``-atan(omega/omega_r)`` of a first-order reset element with corner
    ``omega_r`` (plus pi where ``Q(-v^2) < 0``).

    With ``order = 2`` the constraints leave one coefficient free
    (``b_1 = a_1 + 1``, ``b_2 = a_1 (a_1 + 1)/(1 + a_1 (1 - k_inf))``,
    ``a_2 = k_inf b_2``, ``a_1 > 0``), so the peak cannot be put anywhere: with
    ``k_inf = 0.3`` it lies at ``9.35 omega_r`` or above. The highest peaks
    come from a pair of zeros just below ``omega_peak`` damped at ``zeta_min``:
    a smaller ``zeta_min`` allows more phase, and a deeper notch in ``|C_s|``.

    References
    ----------
    A. Hosseini, PhD thesis, Delft University of Technology, 2026.

    Examples
    --------
    A third-order filter for a CgLp with ``omega_l = 2 pi 50`` rad/s, peaking
    at 100 Hz with at most 15 deg:

    >>> import numpy as np
    >>> from resetlab.cglp import cglp_omega_r
    >>> from resetlab.design import design_shaping_max_phase
    >>> d = design_shaping_max_phase(0.3, cglp_omega_r(2 * np.pi * 50, 0.0), 3,
    ...                              2 * np.pi * 100, np.deg2rad(15.0), starts=10)
    >>> bool(d.feasible), round(float(np.rad2deg(d.phase_at_peak)), 3)
    (True, 15.0)
    """
    k, wr, p, wp, ph_max, n_starts, seed, z_min = _check_shaping_args(
        k_inf, omega_r, order, omega_peak, phase_max, starts, seed, zeta_min)
    problem = _ShapingProblem(k, p, wp / wr, ph_max, z_min)
    rng = np.random.default_rng(seed)
    thetas = [problem.start(rng) for _ in range(n_starts)]
    feasible = [t for t in (_solve(problem, t) for t in thetas) if t is not None]
    if feasible:  # the highest peak; of peaks equal to 1e-9 rad, the smallest residual
        top = max(problem.evaluate(t)[0] for t in feasible)
        best = min((t for t in feasible if problem.evaluate(t)[0] >= top - 1e-9),
                   key=problem.worst)
    else:  # report the nearest shaping filter, not the last iterate of a failed search
        nearest = [t for t, ok in (_nearest(problem, t) for t in thetas)
                   if ok and math.isfinite(problem.worst(t))]
        if not nearest:
            raise RuntimeError(f"design_shaping_max_phase: none of the {n_starts} local searches "
                               "converged (neither SLSQP on the design nor on the least "
                               "violation of its peak conditions)")
        best = min(nearest, key=problem.worst)
    return _shaping_design(problem, best, wr)


def _shaping_design(problem: _ShapingProblem, theta: NDArray, omega_r: float) -> ShapingDesign:
    """The :class:`ShapingDesign` at ``theta``."""
    a, b = problem.polynomials(theta)
    scale = omega_r ** -np.arange(a.size, dtype=float)  # x^k = s^k / omega_r^k
    filt = ct.tf(np.flip(a * scale), np.flip(b * scale))
    worst = problem.worst(theta)
    for arr in (a, b):
        arr.setflags(write=False)
    return ShapingDesign(filt, a, b, problem.evaluate(theta)[0], float(a[-1] / b[-1]),
                         bool(worst < _FEASIBLE), worst, omega_r, problem.v_peak * omega_r,
                         problem.residuals(theta))


# -- loop tuning ------------------------------------------------------------------------------
@dataclass(frozen=True)
class TunedLoop:
    """A loop tuned by :func:`tune_loop`.

    Attributes
    ----------
    gain : float
        The tuned gain (the factor of ``L_1`` over the unit-gain loop) [-].
    parameters : dict
        The tuned extra parameters, ``name -> value`` (in their own units).
    loop : object
        ``build(gain, **parameters)``, checked stable.
    margins : LoopMargins
        ``loop.margins(omega)``: ``omega_b``, PM, GM refined on the loop.
    iterations : int
        Nelder-Mead iterations (0 without extra parameters).
    """

    gain: float
    parameters: dict[str, float]
    loop: Any
    margins: LoopMargins
    iterations: int


def _check_parameters(parameters: Mapping | None) -> dict[str, tuple[float, float, float]]:
    """``name -> (start, low, high)`` checked: finite, ``0 < low <= start <= high``."""
    if parameters is None:
        return {}
    if not isinstance(parameters, Mapping):
        raise TypeError(f"parameters must be a dict name -> (start, low, high); got "
                        f"{describe(parameters)}")
    out = {}
    for name, spec in parameters.items():
        if not isinstance(name, str) or not name.isidentifier() or name == "gain":
            raise ValueError(f"parameters: names must be identifiers other than 'gain'; got "
                             f"{describe(name)}")
        try:
            start, low, high = (finite_scalar(v, f"parameters[{name!r}]") for v in spec)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"parameters[{name!r}] must be three finite numbers (start, low, "
                             f"high); got {describe(spec)}") from exc
        if not 0 < low <= start <= high:
            raise ValueError(f"parameters[{name!r}] must have 0 < low <= start <= high (searched "
                             f"in log coordinates); got (start, low, high) = {describe(spec)}")
        out[name] = (start, low, high)
    return out


def _check_bounds(pm_min: float, gm_min: float) -> tuple[float, float]:
    pm = finite_scalar(pm_min, "pm_min")
    if not 0.0 <= pm < math.pi:
        raise ValueError(f"pm_min must be in [0, pi) [rad]; got {pm!r}")
    gm = finite_scalar(gm_min, "gm_min")
    if gm < 1.0:
        raise ValueError(f"gm_min must be a ratio >= 1 (1: no bound); got {gm!r}")
    return pm, gm


def _built(build: Callable, gain: float, params: dict) -> Any:
    """``build(gain, **params)``, checked to be a loop; a failure gets a note saying where."""
    try:
        loop = build(gain, **params)
    except Exception as exc:
        exc.add_note(f"tune_loop: while calling build(gain={gain!r}, **{params!r})")
        raise
    missing = [m for m in ("open_loop", "margins", "check_stable")
               if not callable(getattr(loop, m, None))]
    if missing:
        raise TypeError(f"build must return a loop with open_loop, margins and check_stable; "
                        f"build(gain={gain!r}, **{params!r}) gave a {type(loop).__name__} "
                        f"without {', '.join(missing)}")
    return loop


def _unit_loop(build: Callable, unit_open_loop: Callable | None, omega: NDArray,
               params: dict) -> NDArray:
    """``L_1`` of the unit-gain loop on ``omega``, from ``unit_open_loop`` or ``build``."""
    if unit_open_loop is None:
        return _built(build, 1.0, params).open_loop(omega, 1)
    try:
        return unit_open_loop(**params)
    except Exception as exc:
        exc.add_note(f"tune_loop: while calling unit_open_loop(**{params!r})")
        raise


def tune_loop(build: Callable[..., Any], omega: ArrayLike, *,
              parameters: Mapping[str, tuple[float, float, float]] | None = None,
              pm_min: float, gm_min: float,
              unit_open_loop: Callable[..., NDArray] | None = None, maxiter: int = 200,
              xatol: float = 1e-4, fatol: float = 1e-7) -> TunedLoop:
    """Maximise the crossover ``omega_b`` of a loop with a gain under PM and GM bounds.

    ``build(gain, **params)`` returns a loop: any object with
    ``open_loop(omega, 1)`` (``L_1`` on ``omega``), ``margins(omega)`` (a
    :class:`~resetlab.margins.LoopMargins`) and ``check_stable()``, such as
    :class:`resetlab.loop.DualLoop`. ``gain`` must multiply ``L_1`` linearly, e.g.
    a gain in series with the controller. It may sit before or after a reset
    element: a reset element is homogeneous (scaling its input by ``c > 0``
    scales its output by ``c`` and leaves the reset instants, the zero
    crossings of the trigger, where they are), so its HOSIDFs do not depend
    on the amplitude and ``L_1`` scales exactly.

    For fixed parameters the largest admissible gain is
    :func:`resetlab.margins.max_admissible_gain` of the sampled unit-gain loop
    (searched within ``[0.01, 100]``: let ``gain = 1`` be within a factor 100
    of the answer), and the cost is ``-omega_b/omega[-1]`` (1 if no gain is
    admissible). The extra parameters are searched with Nelder-Mead in log
    coordinates within their bounds (scipy's bounded Nelder-Mead: vertices
    are clipped to the box; its first simplex steps each log coordinate by
    5 %). Then, as the grid's interpolation can overstate the GM near a sharp
    mode, the gain is corrected with the GM of ``loop.margins`` (GM scales as
    ``1/gain`` exactly).

    Parameters
    ----------
    build : callable
        ``build(gain, **params) -> loop``; ``gain`` [-] > 0.
    omega : array_like, 1-D
        Strictly increasing grid of the crossover searches [rad/s], > 0,
        holding every crossing.
    parameters : dict, optional
        ``name -> (start, low, high)``, extra arguments of ``build``, all
        ``0 < low <= start <= high``, in their own units; none by default.
    pm_min : float
        Smallest phase margin allowed [rad], in [0, pi).
    gm_min : float
        Smallest gain margin allowed [ratio], >= 1.
    unit_open_loop : callable, optional
        ``unit_open_loop(**params) -> L_1`` of ``build(1.0, **params)`` on ``omega``
        (complex array), when it is faster than building the loop.
    maxiter : int
        Nelder-Mead's iteration limit, >= 1.
    xatol, fatol : float
        Nelder-Mead's tolerances on the log parameters [-] and on the cost [-], > 0.

    Returns
    -------
    TunedLoop
        The gain, the parameters, the loop (checked stable), its margins and the
        number of iterations.

    Raises
    ------
    TypeError
        If ``build`` or ``unit_open_loop`` is not callable, ``parameters`` is not a
        dict, or ``build`` returns no loop.
    ValueError
        If ``pm_min``, ``gm_min``, ``parameters``, ``maxiter``, ``xatol`` or
        ``fatol`` is out of range, ``omega`` is not a valid grid, no gain meets
        the bounds at the parameters found, or the admissible gain reaches the
        end of the scan (100).
    resetlab.loop.UnstableLoopError
        If the tuned loop is unstable (from ``loop.check_stable()``).

    Notes
    -----
    ``build`` should not check stability itself (e.g. pass ``check_stability=False``
    to :class:`~resetlab.loop.ResetLoop`): the unit-gain loop need not be stable;
    the tuned one is checked. An exception raised by ``build`` or
    ``unit_open_loop`` propagates as it is, with a note naming the gain and
    parameters of the failing call. Only the GM is corrected after the search:
    the refined PM can fall short of ``pm_min`` by the grid's interpolation error
    (for example 8e-7 rad, 5e-5 deg, with 400 points a decade).
    The reproduction suite's ``tune_case`` is this function on the paper's cases (its
    Sec. IV-A procedure).

    Examples
    --------
    ``1/(s(s+1))`` with a gain keeps 45 deg of phase margin up to ``gain = sqrt(2)``,
    which puts the crossover at 1 rad/s:

    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.design import tune_loop
    >>> from resetlab.loop import DualLoop
    >>> G = ct.tf([1.0], [1.0, 1.0, 0.0])
    >>> t = tune_loop(lambda gain: DualLoop(G, None, ct.tf([gain], [1.0])),
    ...               np.geomspace(0.01, 100.0, 500), pm_min=np.deg2rad(45.0), gm_min=1.0)
    >>> round(t.gain, 4), round(t.margins.omega_b, 4)
    (1.4142, 1.0)
    """
    if not callable(build):
        raise TypeError(f"build must be callable (gain, **params) -> loop; got {describe(build)}")
    if unit_open_loop is not None and not callable(unit_open_loop):
        raise TypeError(f"unit_open_loop must be callable (**params) -> L_1 or None; got "
                        f"{describe(unit_open_loop)}")
    w = as_frequencies(omega)
    pm, gm = _check_bounds(pm_min, gm_min)
    specs = _check_parameters(parameters)
    options = {"xatol": positive_scalar(xatol, "xatol", unit="-"),
               "fatol": positive_scalar(fatol, "fatol", unit="-"),
               "maxiter": count(maxiter, "maxiter")}
    best, iterations = _search(build, unit_open_loop, w, specs, pm, gm, options)
    c = max_admissible_gain(w, _unit_loop(build, unit_open_loop, w, best), pm, gm)
    if c <= 0:
        raise ValueError(f"no gain meets PM >= {rad_to_deg(pm):g} deg (pm_min={pm!r} rad) and "
                         f"GM >= {mag_to_db(gm):g} dB (gm_min={gm!r}) at the parameters "
                         f"{best!r} (gains searched in [0.01, 100])")
    if c >= 100.0 * (1.0 - 1e-12):
        raise ValueError("the admissible gain reaches the end of the scan, 100 times the "
                         f"unit-gain loop's, at the parameters {best!r}: scale build so that "
                         "gain = 1 is within a factor 100 of the answer")
    # the grid's interpolation can overstate GM near a sharp mode: GM scales as 1/gain exactly,
    # so correct the gain with the refined margin
    gm_refined = _built(build, float(c), best).margins(w).gain_margin
    gain = float(c * min(1.0, gm_refined / gm))
    loop = _built(build, gain, best)
    loop.check_stable()
    return TunedLoop(gain, best, loop, loop.margins(w), iterations)


def _search(build: Callable, unit_open_loop: Callable | None, omega: NDArray,
            specs: dict, pm_min: float, gm_min: float, options: dict) -> tuple[dict, int]:
    """Nelder-Mead over the log parameters; ``(best parameters, iterations)``."""
    if not specs:
        return {}, 0
    names = list(specs)

    def params_of(x) -> dict[str, float]:
        return {n: float(v) for n, v in zip(names, np.exp(x), strict=True)}

    def cost(x) -> float:
        L = _unit_loop(build, unit_open_loop, omega, params_of(x))
        c = max_admissible_gain(omega, L, pm_min, gm_min)
        return -crossover(omega, c * L) / omega[-1] if c > 0 else 1.0

    x0 = np.log([specs[n][0] for n in names])
    bounds = [(np.log(specs[n][1]), np.log(specs[n][2])) for n in names]
    sol = minimize(cost, x0, method="Nelder-Mead", bounds=bounds, options=options)
    return params_of(sol.x), int(sol.nit)
