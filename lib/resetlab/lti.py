"""Linear blocks of the paper's controllers as python-control objects.

All corner frequencies are angular [rad/s]. The blocks are the paper's
PI controller, notch filter (Eq. 15), low-pass filter, lead-lag filter
(Eq. 20), non-minimum-phase resonant controller NRC (Eq. 13), the fractional
lead-lag filter of the shaping filter (Eq. 24) with its rational
approximation, and the shaping filter itself (Eq. 22).
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from ._validate import (
    as_frequencies,
    finite_scalar,
    frequency,
    numeric_array,
    positive_scalar,
    siso_lti,
)

__all__ = [
    "pi_controller",
    "notch",
    "lowpass",
    "lead_lag",
    "nrc",
    "nrc_gain",
    "FractionalLeadLag",
    "RationalFit",
    "fractional_lead_lag",
    "fit_rational",
    "shaping_filter",
    "evaluate",
    "frd_response",
]


def evaluate(sys: object, omega: ArrayLike) -> NDArray[np.complex128]:
    """Complex response ``sys(j omega)`` of a SISO system on any grid [rad/s].

    Parameters
    ----------
    sys : control.LTI or callable
        A python-control SISO system (``FrequencyResponseData`` is
        interpolated by :func:`frd_response`), or any object with
        ``__call__(s)`` such as :class:`resetlab.plant.ModalPlant` or
        :class:`FractionalLeadLag`.
    omega : array_like
        Angular frequencies [rad/s], finite and > 0; any shape.

    Returns
    -------
    ndarray of complex
        ``sys(j omega)``, the shape of ``omega``.

    Raises
    ------
    TypeError
        If ``sys`` is neither an LTI system nor callable, ``omega`` is not real numbers
        (text, booleans, complex numbers and Python objects are refused), or ``sys``
        returns something other than numbers.
    ValueError
        If ``sys`` is not SISO, ``omega`` holds a value that is not finite, not > 0 or outside
        :data:`resetlab._validate.FREQUENCY_RANGE`, (measured data) lies outside the
        measured range, or ``sys(j omega)`` is not finite (a pole on the imaginary
        axis, or a response beyond double precision).

    Notes
    -----
    Named ``evaluate`` (not ``frequency_response``) because
    ``control.frequency_response`` returns a response object, not an array.

    Examples
    --------
    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.lti import evaluate
    >>> evaluate(ct.tf([1], [1, 1]), np.array([1.0]))
    array([0.5-0.5j])
    """
    w = as_frequencies(omega)
    if isinstance(sys, ct.FrequencyResponseData):
        return frd_response(sys, w)
    if not callable(sys):  # python-control LTI objects and plant objects alike are
        raise TypeError(f"sys must be a python-control LTI or callable; got "
                        f"{type(sys).__name__}")
    if isinstance(sys, ct.LTI) and not sys.ninputs == sys.noutputs == 1:
        raise ValueError(f"sys must be SISO; got {sys.ninputs} inputs, {sys.noutputs} outputs")
    s = 1j * w.reshape(-1)  # python-control evaluates 1-D lists only; any shape here
    with np.errstate(all="ignore"):  # an overflow or a pole on the axis: refused below
        if type(sys) is ct.TransferFunction:
            # What TransferFunction.horner computes (the same polyval, the same numbers),
            # without its general MIMO and argument handling: this is the library's most
            # frequent call, often on one frequency (a crossing refined point by point).
            h = np.polyval(sys.num_array[0, 0], s) / np.polyval(sys.den_array[0, 0], s)
        else:
            h = sys(s, warn_infinite=False) if isinstance(sys, ct.LTI) else sys(s)
    h = numeric_array(h, "sys(j omega)", "complex numbers", complex_ok=True).reshape(w.shape)
    bad = ~np.isfinite(h)
    if np.any(bad):
        raise ValueError(f"sys(j omega) is not finite at omega={float(w[bad].flat[0])!r} rad/s "
                         f"({int(bad.sum())} of {w.size} frequencies): a pole on the imaginary "
                         "axis, or a response beyond double precision there")
    return h


def frd_response(data: ct.FrequencyResponseData, omega: ArrayLike) -> NDArray[np.complex128]:
    """Response of measured data at ``omega`` [rad/s], interpolated inside its range.

    Magnitude is interpolated in log-log and the unwrapped phase linearly in
    log-frequency. Frequencies outside the measured range raise: a harmonic
    ``n omega`` above the last measured frequency cannot be evaluated.

    Parameters
    ----------
    data : control.FrequencyResponseData
        SISO measured response.
    omega : array_like
        Angular frequencies [rad/s] inside the measured range.

    Returns
    -------
    ndarray of complex
        The interpolated response, the shape of ``omega``.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers (text, booleans, complex numbers, Python objects).
    ValueError
        If a frequency lies outside the measured range (or is not finite and > 0).

    Examples
    --------
    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.lti import frd_response
    >>> w = np.geomspace(1.0, 100.0, 201)
    >>> data = ct.frd(ct.tf([1.0], [1.0, 0.0])(1j * w), w)  # 1/s sampled
    >>> r = frd_response(data, [5.0])[0]
    >>> round(float(abs(r)) * 5.0, 6), round(float(np.rad2deg(np.angle(r))), 6)
    (1.0, -90.0)
    """
    w = as_frequencies(omega)
    grid = np.asarray(data.omega, dtype=float)
    resp = np.asarray(data.frdata if hasattr(data, "frdata") else data.fresp).reshape(-1)
    if w.min() < grid.min() * (1 - 1e-12) or w.max() > grid.max() * (1 + 1e-12):
        raise ValueError(
            f"omega in [{w.min():.6g}, {w.max():.6g}] rad/s is outside the measured range "
            f"[{grid.min():.6g}, {grid.max():.6g}] rad/s of the frequency-response data "
            "(for harmonic n the data must cover n*omega)")
    lw = np.log(grid)
    mag = np.exp(np.interp(np.log(w), lw, np.log(np.abs(resp))))
    ph = np.interp(np.log(w), lw, np.unwrap(np.angle(resp)))
    return mag * np.exp(1j * ph)


def _tf(num: list[float], den: list[float], what: str) -> ct.TransferFunction:
    """``control.tf(num, den)``, its coefficients checked finite (each argument can be, and
    a product of two overflow: a gain of 1e300 at a corner of 1e10 rad/s)."""
    if not all(np.isfinite(c) for c in (*num, *den)):
        raise ValueError(f"{what} has coefficients beyond double precision (num {num!r}, den "
                         f"{den!r}); its arguments are out of any useful range")
    return ct.tf(num, den)


def pi_controller(k_p: float, omega_i: float) -> ct.TransferFunction:
    """PI controller ``k_p (1 + omega_i/s)`` (paper Eq. 14).

    Parameters
    ----------
    k_p : float
        Proportional gain [plant input per error unit], finite.
    omega_i : float
        Integrator corner [rad/s], > 0.

    Returns
    -------
    control.TransferFunction
        ``(k_p s + k_p omega_i)/s``.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``k_p`` is not finite, ``omega_i`` is not > 0 or outside
        :data:`resetlab._validate.FREQUENCY_RANGE`, or ``k_p omega_i`` overflows.

    Examples
    --------
    At its corner the PI has gain ``sqrt(2) k_p`` and phase -45 deg:

    >>> from resetlab.lti import evaluate, pi_controller
    >>> complex(evaluate(pi_controller(2.0, 100.0), [100.0])[0])
    (2-2j)
    """
    k_p = finite_scalar(k_p, "k_p")
    omega_i = frequency(omega_i, "omega_i")
    return _tf([k_p, k_p * omega_i], [1.0, 0.0], f"pi_controller({k_p!r}, {omega_i!r})")


def notch(omega_n: float, q_num: float, q_den: float) -> ct.TransferFunction:
    """Notch filter of the paper's Eq. (15).

    ``((s/w)^2 + s/(q_num w) + 1) / ((s/w)^2 + s/(q_den w) + 1)`` with
    ``w = omega_n``. A notch when ``q_num > q_den``; a peak otherwise.

    Parameters
    ----------
    omega_n : float
        Centre frequency [rad/s], > 0.
    q_num, q_den : float
        Quality factors of numerator and denominator [-], > 0.

    Returns
    -------
    control.TransferFunction
        Unity gain at DC and high frequency, ``q_den/q_num`` at ``omega_n``.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If an argument is not > 0, ``omega_n`` is outside
        :data:`resetlab._validate.FREQUENCY_RANGE`, or a coefficient overflows (a
        quality factor too small).

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.lti import evaluate, notch
    >>> np.abs(evaluate(notch(100.0, 40.0, 5.0), [1e-3, 100.0, 1e6])).round(6).tolist()
    [1.0, 0.125, 1.0]
    """
    w = frequency(omega_n, "omega_n")
    q1 = positive_scalar(q_num, "q_num", unit="-")
    q2 = positive_scalar(q_den, "q_den", unit="-")
    with np.errstate(all="ignore"):  # a Q so small that 1/(Q w) overflows: refused by _tf
        a2, a1, b1 = (float(np.divide(1.0, x)) for x in (w * w, q1 * w, q2 * w))
    return _tf([a2, a1, 1.0], [a2, b1, 1.0], f"notch({w!r}, {q1!r}, {q2!r})")


def lowpass(omega_lpf: float) -> ct.TransferFunction:
    """First-order low-pass ``omega_lpf/(s + omega_lpf)`` (paper Eq. 14).

    Parameters
    ----------
    omega_lpf : float
        Corner frequency [rad/s], > 0.

    Returns
    -------
    control.TransferFunction

    Raises
    ------
    TypeError
        If ``omega_lpf`` is not a real number.
    ValueError
        If ``omega_lpf`` is not > 0 or outside :data:`resetlab._validate.FREQUENCY_RANGE`.
    """
    w = frequency(omega_lpf, "omega_lpf")
    return ct.tf([w], [1.0, w])


def lead_lag(omega_l: float, omega_f: float) -> ct.TransferFunction:
    """Lead-lag ``(1 + s/omega_l)/(1 + s/omega_f)`` (paper Eq. 20).

    Parameters
    ----------
    omega_l : float
        Zero (lead corner) [rad/s], > 0.
    omega_f : float
        Pole (lag corner) [rad/s], > 0; a lead filter when ``omega_f > omega_l``.

    Returns
    -------
    control.TransferFunction
        Unity gain at DC, ``omega_f/omega_l`` at high frequency.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If an argument is not > 0 or outside :data:`resetlab._validate.FREQUENCY_RANGE`.
    """
    wl = frequency(omega_l, "omega_l")
    wf = frequency(omega_f, "omega_f")
    return ct.tf([1.0 / wl, 1.0], [1.0 / wf, 1.0])


def nrc(k: float, omega_a: float) -> ct.TransferFunction:
    """Non-minimum-phase resonant controller ``k (s - omega_a)/(s + omega_a)`` (Eq. 13).

    Parameters
    ----------
    k : float
        Gain [plant input per plant output], finite.
    omega_a : float
        Corner frequency [rad/s], > 0.

    Returns
    -------
    control.TransferFunction
        An all-pass of gain ``|k|``: DC gain ``-k``, phase ``+90`` deg at ``omega_a``.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``k`` is not finite, ``omega_a`` is not > 0 or outside
        :data:`resetlab._validate.FREQUENCY_RANGE`, or ``k omega_a`` overflows.

    Notes
    -----
    The paper tunes ``k = gamma/|G(0)|`` and ``omega_a = n omega_n``
    (:func:`nrc_gain`). Its DC gain is ``-k``, so with ``gamma = 1`` the inner
    loop ``1 + G(0) C_d(0)`` vanishes: the damped plant ``G/(1 + G C_d)`` has a
    pole at ``s = 0``.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.lti import evaluate, nrc
    >>> K = nrc(2.0, 100.0)
    >>> float(K.dcgain()), np.abs(evaluate(K, [1.0, 100.0, 1e4])).round(12).tolist()
    (-2.0, [2.0, 2.0, 2.0])
    >>> np.rad2deg(np.angle(evaluate(K, [100.0]))).round(6).tolist()
    [90.0]
    """
    k = finite_scalar(k, "k")
    w = frequency(omega_a, "omega_a")
    return _tf([k, -k * w], [1.0, w], f"nrc({k!r}, {w!r})")


def nrc_gain(dc_gain: float, gamma: float = 1.0) -> float:
    """NRC gain ``k = gamma/|G(0)|`` of the paper (after Eq. 13).

    Parameters
    ----------
    dc_gain : float
        DC gain ``G(0)`` of the plant [plant output per plant input], non-zero.
    gamma : float
        Fraction of the full inner-loop DC gain [-], > 0 (1: ``|G(0) C_d(0)| = 1``).

    Returns
    -------
    float
        ``k`` [plant input per plant output].

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``dc_gain`` is zero or not finite, or ``gamma`` is not > 0.
    """
    g0 = finite_scalar(dc_gain, "dc_gain")
    if g0 == 0:
        raise ValueError("dc_gain must be non-zero; got 0.0")
    gamma = positive_scalar(gamma, "gamma", unit="-")
    return gamma / abs(g0)


@dataclass(frozen=True)
class FractionalLeadLag:
    """Fractional lead-lag ``((1 + s/omega_L)/(1 + s/omega_H))**lam`` (paper Eq. 24).

    Not rational, so not an LTI object: it is evaluated exactly (principal
    branch) by calling it on ``s``, and approximated by :meth:`fit`.

    Parameters
    ----------
    omega_L : float
        Lower corner [rad/s], > 0.
    omega_H : float
        Upper corner [rad/s], > ``omega_L``.
    lam : float
        Fractional exponent lambda [-], finite (> 0 a lead, < 0 a lag).

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If a corner is not > 0 or outside :data:`resetlab._validate.FREQUENCY_RANGE`,
        ``omega_H <= omega_L`` or ``lam`` is not finite.

    Examples
    --------
    >>> from resetlab.lti import FractionalLeadLag
    >>> f = FractionalLeadLag(10.0, 1000.0, 0.5)
    >>> round(abs(complex(f(1e9j))), 6)  # high-frequency gain (omega_H/omega_L)**lam
    10.0
    """

    omega_L: float
    omega_H: float
    lam: float

    def __post_init__(self) -> None:
        wl = frequency(self.omega_L, "omega_L")
        wh = frequency(self.omega_H, "omega_H")
        if wh <= wl:
            raise ValueError(f"omega_H must be > omega_L; got omega_H={wh!r}, omega_L={wl!r}")
        finite_scalar(self.lam, "lam")

    def __call__(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Evaluate the filter exactly (principal branch) at complex ``s``.

        Parameters
        ----------
        s : array_like
            Complex frequencies [rad/s], e.g. ``1j * omega``.

        Returns
        -------
        ndarray of complex
            The shape of ``s``.

        Raises
        ------
        TypeError
            If ``s`` is not complex or real numbers (text, booleans, Python objects).
        """
        s = numeric_array(s, "s", "complex numbers", complex_ok=True)
        return ((1 + s / self.omega_L) / (1 + s / self.omega_H)) ** self.lam

    def default_band(self) -> tuple[float, float]:
        """Fit band [rad/s]: a decade below omega_L to a decade above omega_H.

        Returns
        -------
        (float, float)
            ``(omega_L/10, 10 omega_H)`` [rad/s].
        """
        return (self.omega_L / 10.0, self.omega_H * 10.0)

    def fit(self, order: int = 2, band: tuple[float, float] | None = None,
            n_points: int = 400) -> "RationalFit":
        """Rational approximation of this filter over ``band`` (see :func:`fit_rational`).

        Parameters
        ----------
        order : int
            Numerator and denominator degree, 1..8.
        band : (float, float), optional
            Fit band [rad/s], ``(low, high)``; default :meth:`default_band`.
        n_points : int
            Log-spaced fit frequencies over the band.

        Returns
        -------
        RationalFit

        Raises
        ------
        ValueError
            If ``band`` is not ``(low, high)`` with ``0 < low < high`` or ``order``
            is not in 1..8.
        """
        band = self.default_band() if band is None else band
        omega = np.geomspace(*_check_band(band), n_points)
        return fit_rational(omega, self(1j * omega), order=order)


def fractional_lead_lag(omega_L: float, omega_H: float, lam: float) -> FractionalLeadLag:
    """The fractional lead-lag filter ``C_L(s)`` of paper Eq. (24).

    Parameters
    ----------
    omega_L, omega_H : float
        Lower and upper corners [rad/s], ``0 < omega_L < omega_H``.
    lam : float
        Fractional exponent lambda [-].

    Returns
    -------
    FractionalLeadLag

    Raises
    ------
    TypeError, ValueError
        As :class:`FractionalLeadLag`.
    """
    return FractionalLeadLag(*(finite_scalar(v, n) for v, n in
                               ((omega_L, "omega_L"), (omega_H, "omega_H"), (lam, "lam"))))


@dataclass(frozen=True)
class RationalFit:
    """Result of :func:`fit_rational`.

    Attributes
    ----------
    sys : control.TransferFunction
        The fitted transfer function (stable denominator).
    omega : ndarray
        Fit grid [rad/s].
    max_rel_error, rms_rel_error : float
        Maximum and RMS of ``|fit - data|/|data|`` over the grid.
    max_phase_error : float
        Maximum phase error over the grid [rad].
    """

    sys: ct.TransferFunction
    omega: NDArray[np.float64]
    max_rel_error: float
    rms_rel_error: float
    max_phase_error: float


def _check_band(band: tuple[float, float]) -> tuple[float, float]:
    lo, hi = (frequency(b, "band") for b in band)
    if hi <= lo:
        raise ValueError(f"band must be (low, high) with high > low [rad/s]; got {band!r}")
    return lo, hi


def _denominator(theta: NDArray, order: int) -> NDArray:
    """Monic stable denominator from log-parameterised first/second-order factors."""
    den = np.array([1.0])
    for i in range(order // 2):  # np.convolve: np.polymul's product without its overhead
        a1, a0 = np.exp(theta[2 * i : 2 * i + 2])
        den = np.convolve(den, [1.0, a1, a0])
    if order % 2:
        den = np.convolve(den, [1.0, np.exp(theta[-1])])
    return den


def fit_rational(omega: ArrayLike, response: ArrayLike, order: int = 2) -> RationalFit:
    """Fit ``b(s)/a(s)`` (both of degree ``order``) to a complex frequency response.

    A nonlinear least-squares fit of the relative complex error over the grid,
    like MATLAB's ``invfreqs`` but with the denominator parameterised as a
    product of first- and second-order factors with positive coefficients, so
    the fit is stable by construction. For a fixed denominator the numerator
    is linear in the error and is solved for exactly at every step (variable
    projection); the denominator starts from a linear (Levy) fit.

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s], all > 0.
    response : array_like
        Complex response at ``omega`` [-], finite and non-zero, same size.
    order : int
        Numerator and denominator degree, 1..8.

    Returns
    -------
    RationalFit
        The fitted transfer function and its errors over the grid.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers or ``response`` not complex or real numbers
        (text, booleans and Python objects are refused).
    ValueError
        If ``omega`` is not finite and > 0, ``response`` is not finite and non-zero,
        or ``order`` is not an integer in 1..8.

    Examples
    --------
    A rational response is recovered to rounding:

    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab.lti import fit_rational
    >>> w = np.geomspace(0.1, 10.0, 100)
    >>> fit = fit_rational(w, ct.tf([1.0, 2.0], [1.0, 0.4, 4.0])(1j * w), order=2)
    >>> fit.max_rel_error < 1e-9
    True
    >>> den = fit.sys.den[0][0]
    >>> (den / den[0]).round(6).tolist()
    [1.0, 0.4, 4.0]
    """
    w = as_frequencies(omega)
    h = numeric_array(response, "response", "complex numbers", complex_ok=True)
    if h.size != w.size:
        raise ValueError(f"response must have omega's {w.size} points; got {h.size}")
    h = h.reshape(w.shape)
    if not np.all(np.isfinite(h)) or np.any(h == 0):
        raise ValueError("response must be finite and non-zero at every frequency")
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 1 <= order <= 8:
        raise ValueError(f"order must be an integer in 1..8; got {order!r}")
    scale = np.sqrt(w.min() * w.max())  # fit in s/scale for conditioning
    s = 1j * w / scale
    vander = np.vander(s, order + 1)  # columns s^order ... s^0

    def numerator(den: NDArray) -> NDArray:
        a = np.polyval(den, s)
        m = vander / (a * h)[:, None]
        lhs = np.vstack([m.real, m.imag])
        rhs = np.concatenate([np.ones(w.size), np.zeros(w.size)])
        return np.linalg.lstsq(lhs, rhs, rcond=None)[0]

    def residual(theta: NDArray) -> NDArray:
        den = _denominator(theta, order)
        e = np.polyval(numerator(den), s) / (np.polyval(den, s) * h) - 1.0
        return np.concatenate([e.real, e.imag])

    theta0 = _levy_start(s, h, order)
    sol = least_squares(residual, theta0, method="lm", xtol=1e-14, ftol=1e-14, max_nfev=20000)
    den = _denominator(sol.x, order)
    num = numerator(den)
    # back to the unscaled variable: p(s/scale)
    powers = scale ** -np.arange(order, -1, -1.0)
    sys = ct.tf(num * powers, den * powers)
    fit = np.asarray(sys(1j * w)).reshape(w.shape)
    rel = np.abs(fit / h - 1.0)
    phase = np.abs(np.angle(fit / h))
    return RationalFit(sys, w, float(rel.max()), float(np.sqrt(np.mean(rel**2))),
                       float(phase.max()))


def _levy_start(s: NDArray, h: NDArray, order: int) -> NDArray:
    """Starting denominator factors from a linear least-squares (Levy) fit."""
    # h a(s) = b(s), a monic: unknowns a_1..a_n, b_0..b_n
    cols = [-(h * s ** (order - k)) for k in range(1, order + 1)] + [
        s ** (order - k) for k in range(order + 1)
    ]
    m = np.stack(cols, axis=1)
    rhs = h * s**order
    x = np.linalg.lstsq(np.vstack([m.real, m.imag]), np.concatenate([rhs.real, rhs.imag]),
                        rcond=None)[0]
    roots = np.roots(np.concatenate([[1.0], x[:order]]))
    roots = -np.abs(roots.real) + 1j * roots.imag  # reflect into the left half plane
    roots = np.where(np.abs(roots) < 1e-3, -1e-3, roots)
    theta = []
    cplx = sorted(roots, key=lambda r: -abs(r.imag))
    while len(cplx) >= 2:
        r1, r2 = cplx.pop(0), cplx.pop(0)
        quad = np.real(np.poly([r1, r2]))
        theta += [np.log(max(quad[1], 1e-6)), np.log(max(quad[2], 1e-6))]
    if cplx:
        theta.append(np.log(max(-cplx[0].real, 1e-6)))
    return np.array(theta, dtype=float)


def shaping_filter(reset_bl: ct.LTI, omega_L: float, omega_H: float, lam: float, Q: float,
                   fit_order: int = 2, band: tuple[float, float] | None = None
                   ) -> ct.TransferFunction:
    """Shaping filter ``C_s = R_bl/(N_s1 N_s2 C_L)`` of the paper's Eq. (22)-(24).

    Parameters
    ----------
    reset_bl : control.LTI
        Base-linear transfer function ``R_bl(s)`` of the reset element (PFORE).
    omega_L, omega_H : float
        Bounds of the phase-lead interval [rad/s], ``omega_H > omega_L``.
    lam : float
        Fractional exponent lambda of ``C_L`` (Eq. 24).
    Q : float
        Quality factor of the notches ``N_s1`` (at omega_L) and ``N_s2`` (at omega_H).
    fit_order : int
        Order of the rational approximation of ``C_L`` (the paper: 2).
    band : (float, float), optional
        Fit band [rad/s]; default a decade beyond each of omega_L and omega_H.

    Returns
    -------
    control.TransferFunction
        ``C_s(s)``; as the paper, with ``C_L`` replaced by its rational fit.

    Raises
    ------
    TypeError
        If ``reset_bl`` is not a python-control LTI.
    ValueError
        If ``reset_bl`` is not SISO continuous-time, a corner or ``Q`` is not > 0,
        ``omega_H <= omega_L`` or ``fit_order`` is not in 1..8.

    Examples
    --------
    The shaping filter of a toy CgLp's PFORE, its phase lead interval 50..500 rad/s:

    >>> import numpy as np
    >>> from resetlab import design_cglp
    >>> from resetlab.lti import evaluate, shaping_filter
    >>> cg = design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> cs = shaping_filter(cg.reset_element.base_linear, 50.0, 500.0, lam=-0.4, Q=1.3)
    >>> cs.poles().size
    7
    >>> np.rad2deg(np.angle(evaluate(cs, [50.0, 500.0]))).round(1).tolist()
    [-11.7, -5.0]
    """
    siso_lti(reset_bl, "reset_bl")
    c_l = fractional_lead_lag(omega_L, omega_H, lam).fit(order=fit_order, band=band).sys
    n_s1 = notch(omega_L, 1.0, Q)  # Eq. (23): numerator Q = 1, denominator Q
    n_s2 = notch(omega_H, Q, 1.0)
    return ct.minreal(ct.tf(reset_bl) / (n_s1 * n_s2 * c_l), verbose=False)
