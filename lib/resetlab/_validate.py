"""Argument checks shared by the public functions (private module).

Every public function validates at its boundary with these helpers, so a bad
argument raises ``ValueError``/``TypeError`` naming the argument, its value and
what is allowed, instead of surfacing later as a NaN or a numpy traceback.
"""

from __future__ import annotations

import numbers

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "numeric_array",
    "as_frequencies",
    "frequency",
    "FREQUENCY_RANGE",
    "positive_scalar",
    "finite_scalar",
    "harmonic_order",
    "siso_lti",
    "describe",
    "count",
    "rng_seed",
    "sample_counts",
    "MAX_SAMPLES",
]

#: The frequencies :func:`as_frequencies` accepts [rad/s]: far beyond any control loop on
#: either side, and narrow enough that the responses of ordinary systems (powers of ``omega``
#: up to about the 24th, ``1/omega^2``) neither overflow nor underflow double precision.
FREQUENCY_RANGE = (1e-12, 1e12)

#: The largest number of samples :func:`sample_counts` returns: every integer up to it is a
#: float, so no count computed from durations is rounded or wraps around as an int64.
MAX_SAMPLES = 2**53

_KIND_NAMES = {"b": "booleans", "c": "complex numbers", "O": "Python objects",
               "U": "text", "S": "bytes", "M": "dates", "m": "time deltas", "V": "records"}
_KIND_HINTS = {"b": "not numbers here: convert them first if 0 and 1 are meant",
               "c": "the imaginary part would be lost: pass np.real(x) if only it is meant",
               "O": "e.g. None, a ragged nesting, or integers too large for a float",
               "U": "not parsed: convert it first, e.g. float(x)",
               "S": "not parsed: convert them first, e.g. float(x)"}


def describe(value: object, limit: int = 60) -> str:
    """Return a short printable form of a value for error messages.

    Parameters
    ----------
    value : object
        Any value.
    limit : int
        Longest text returned [characters]; longer reprs are cut and end in ``...``.

    Returns
    -------
    str
        ``repr(value)``, at most ``limit`` characters.

    Examples
    --------
    >>> from resetlab._validate import describe
    >>> describe(list(range(100)), limit=12)
    '[0, 1, 2,...'
    """
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def numeric_array(value: object, name: str, what: str = "real numbers", *,
                  complex_ok: bool = False) -> NDArray[np.float64] | NDArray[np.complex128]:
    """Return ``value`` as a float (or complex) array, refusing what is not numbers.

    ``np.asarray(value, dtype=float)`` parses text (``'1.0'``), turns booleans into 0
    and 1, drops imaginary parts with only a ``ComplexWarning`` and converts Python
    objects one by one; here the dtype of ``np.asarray(value)`` must be integer or
    float (or complex, with ``complex_ok``), so each of these is a ``TypeError`` that
    names the argument and the dtype it had. Shape and values are not checked.

    Parameters
    ----------
    value : array_like
        Numbers, any shape (empty too).
    name : str
        Name of the argument in error messages.
    what : str
        What the argument must be, for the message (e.g. ``'real numbers [rad/s]'``).
    complex_ok : bool
        Accept complex numbers (the result is then complex).

    Returns
    -------
    ndarray of float or complex
        ``value`` as float64 (complex128 with ``complex_ok``), same shape.

    Raises
    ------
    TypeError
        If ``value`` is not an array of numbers of an integer or float (or complex)
        dtype: text, bytes, booleans, Python objects (None, ragged nestings, integers
        too large for a float), or complex numbers without ``complex_ok``.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab._validate import numeric_array
    >>> numeric_array([1, 2.5], "x").tolist()
    [1.0, 2.5]
    >>> numeric_array(np.array([1.0 + 0j]), "x")
    Traceback (most recent call last):
    ...
    TypeError: x must be real numbers; got array([1.+0.j]) of dtype complex128 (complex ...)
    >>> numeric_array(["1", "2"], "x")
    Traceback (most recent call last):
    ...
    TypeError: x must be real numbers; got ['1', '2'] of dtype <U1 (text; not parsed: ...)
    """
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # a ragged nesting, an object numpy refuses
        raise TypeError(f"{name} must be {what}; got {describe(value)} (not an array of "
                        f"numbers: {exc})") from None
    kind = arr.dtype.kind
    if kind not in ("iufc" if complex_ok else "iuf"):
        about = _KIND_NAMES.get(kind, "not numbers")
        hint = _KIND_HINTS.get(kind)
        raise TypeError(f"{name} must be {what}; got {describe(value)} of dtype {arr.dtype} "
                        f"({about}{'; ' + hint if hint else ''})")
    with np.errstate(over="ignore"):  # a long double beyond float64: inf, refused by callers
        return arr.astype(complex if complex_ok else float, copy=False)


def as_frequencies(omega: ArrayLike, name: str = "omega") -> NDArray[np.float64]:
    """Return ``omega`` as a float array, all finite and in :data:`FREQUENCY_RANGE` [rad/s].

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s], any shape, at least one; real numbers of an
        integer or float dtype (see :func:`numeric_array`), between 1e-12 and 1e12 rad/s.
    name : str
        Name of the argument in error messages.

    Returns
    -------
    ndarray of float
        ``omega`` as floats, same shape.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers (text, booleans, complex numbers, Python
        objects: :func:`numeric_array`).
    ValueError
        If ``omega`` is empty or holds a value that is not finite, not > 0, or outside
        :data:`FREQUENCY_RANGE`.

    Examples
    --------
    >>> from resetlab._validate import as_frequencies
    >>> as_frequencies([1, 10]).tolist()
    [1.0, 10.0]
    >>> as_frequencies([1.0, -1.0])
    Traceback (most recent call last):
    ...
    ValueError: omega must be finite and > 0 [rad/s]; got ...-1.0... (1 bad value(s) of 2)
    >>> as_frequencies([1.0, 1e300])
    Traceback (most recent call last):
    ...
    ValueError: omega must be in [1e-12, 1e12] rad/s ...; got 1e+300 (1 value(s) of 2 outside)
    """
    arr = numeric_array(omega, name, "real numbers [rad/s]")
    lo, hi = FREQUENCY_RANGE
    # The common case in two reductions (a NaN fails both comparisons); the checks below only
    # say what is wrong. Scalar grids (a crossing refined point by point) call this most.
    if arr.size and lo <= arr.min() and arr.max() <= hi:
        return arr
    if arr.size == 0:
        raise ValueError(f"{name} must hold at least one frequency; got an empty array")
    bad = ~np.isfinite(arr) | (arr <= 0)
    if np.any(bad):
        first = arr[bad].flat[0]
        raise ValueError(
            f"{name} must be finite and > 0 [rad/s]; got {first!r} "
            f"({int(bad.sum())} bad value(s) of {arr.size})"
        )
    out = (arr < lo) | (arr > hi)
    lo_text, hi_text = (f"{x:g}".replace("e+", "e") for x in FREQUENCY_RANGE)
    if np.any(out):
        raise ValueError(
            f"{name} must be in [{lo_text}, {hi_text}] rad/s (beyond, the frequency responses of "
            f"ordinary systems over- or underflow double precision); got "
            f"{float(arr[out].flat[0])!r} ({int(out.sum())} value(s) of {arr.size} outside)")
    return arr


def frequency(value: object, name: str) -> float:
    """Return one angular frequency [rad/s]: a real number > 0 in :data:`FREQUENCY_RANGE`.

    :func:`positive_scalar` for the number, then :func:`as_frequencies` for the range
    (a corner frequency of 1e-300 rad/s squares to 0, one of 1e200 overflows).

    Parameters
    ----------
    value : float
        The frequency [rad/s].
    name : str
        Name of the argument in error messages.

    Returns
    -------
    float

    Raises
    ------
    TypeError
        If ``value`` is not a real number.
    ValueError
        If ``value`` is not finite, not > 0, or outside :data:`FREQUENCY_RANGE`.

    Examples
    --------
    >>> from resetlab._validate import frequency
    >>> frequency(100, "omega_n")
    100.0
    >>> frequency(1e-300, "omega_n")
    Traceback (most recent call last):
    ...
    ValueError: omega_n must be in [1e-12, 1e12] rad/s ...; got 1e-300 (1 value(s) of 1 outside)
    """
    return float(as_frequencies(positive_scalar(value, name), name))


def finite_scalar(value: object, name: str) -> float:
    """Return ``value`` as a finite float or raise naming ``name``.

    Parameters
    ----------
    value : float or array_like
        A real number, or an array of one element of an integer or float dtype;
        bools, complex numbers and text are refused (arrays of them too).
    name : str
        Name of the argument in error messages.

    Returns
    -------
    float

    Raises
    ------
    TypeError
        If ``value`` is not a real number (a bool, a complex number, text, or an
        array of another dtype: :func:`numeric_array`).
    ValueError
        If ``value`` is not a scalar or not finite (an integer too large for a
        float included).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.ndarray):
        raise TypeError(f"{name} must be a real number; got {describe(value)}")
    if isinstance(value, np.ndarray):
        arr = numeric_array(value, name, "a real number")
    else:
        try:
            arr = np.asarray(float(value))
        except OverflowError:
            raise ValueError(f"{name} must be finite; got {describe(value)} (too large for a "
                             "float)") from None
    if arr.shape not in ((), (1,), (1, 1)):
        raise ValueError(f"{name} must be a scalar; got shape {arr.shape}")
    out = float(arr.reshape(()))
    if not np.isfinite(out):
        raise ValueError(f"{name} must be finite; got {out!r}")
    return out


def positive_scalar(value: object, name: str, unit: str = "rad/s", *,
                    allow_zero: bool = False) -> float:
    """Return ``value`` as a finite float > 0 (or >= 0) or raise naming ``name``.

    Parameters
    ----------
    value : float
        A real number (see :func:`finite_scalar`).
    name : str
        Name of the argument in error messages.
    unit : str
        Unit shown in the error message (default rad/s).
    allow_zero : bool
        Accept 0 too (a value >= 0: a tolerance, a duration that may be empty).

    Returns
    -------
    float

    Raises
    ------
    TypeError
        If ``value`` is not a real number.
    ValueError
        If ``value`` is not finite, or not > 0 (not >= 0 with ``allow_zero``).

    Examples
    --------
    >>> from resetlab._validate import positive_scalar
    >>> positive_scalar(0.0, "tol", "-", allow_zero=True)
    0.0
    >>> positive_scalar(-1e-9, "tol", "-", allow_zero=True)
    Traceback (most recent call last):
    ...
    ValueError: tol must be >= 0 [-]; got -1e-09
    """
    out = finite_scalar(value, name)
    if out < 0 or (out == 0 and not allow_zero):
        raise ValueError(f"{name} must be {'>=' if allow_zero else '>'} 0 [{unit}]; "
                         f"got {out!r}")
    return out


def harmonic_order(n: object, name: str = "n") -> int:
    """Return ``n`` as a positive int (a harmonic order).

    Parameters
    ----------
    n : int
        Harmonic order, an integer >= 1 (bools and floats are refused).
    name : str
        Name of the argument in error messages.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 1.
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or int(n) < 1:
        raise ValueError(f"{name} must be a positive integer harmonic order; got {describe(n)}")
    return int(n)


def siso_lti(sys: object, name: str, allow_none: bool = False) -> ct.LTI | None:
    """Check that ``sys`` is a continuous-time SISO python-control LTI (or None if allowed).

    Parameters
    ----------
    sys : control.LTI or None
        The system to check.
    name : str
        Name of the argument in error messages.
    allow_none : bool
        Accept None (an absent optional block).

    Returns
    -------
    control.LTI or None
        ``sys`` itself.

    Raises
    ------
    TypeError
        If ``sys`` is not a python-control LTI (or None when allowed).
    ValueError
        If ``sys`` is not SISO or not continuous-time.
    """
    if sys is None and allow_none:
        return None
    if not isinstance(sys, ct.LTI):
        allowed = "a python-control LTI (tf, ss, zpk)" + (" or None" if allow_none else "")
        raise TypeError(f"{name} must be {allowed}; got {describe(sys)}")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO; got {sys.ninputs} inputs, {sys.noutputs} outputs")
    if isinstance(sys, ct.TransferFunction):
        num, den = (np.trim_zeros(np.atleast_1d(np.asarray(p, dtype=float)), "f")
                    for p in (sys.num[0][0], sys.den[0][0]))
        if num.size > den.size:
            raise ValueError(f"{name} must be proper (numerator degree <= denominator degree); "
                             f"got degrees {num.size - 1} over {den.size - 1}")
    if not ct.isctime(sys, strict=False):
        raise ValueError(f"{name} must be continuous-time; got dt={sys.dt!r}")
    return sys


def count(value: object, name: str, minimum: int = 1) -> int:
    """Return ``value`` as an int >= ``minimum`` (bools refused) or raise naming ``name``.

    Parameters
    ----------
    value : int
        The count.
    name : str
        Name of the argument in error messages.
    minimum : int
        Smallest value allowed.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``value`` is not an integer >= ``minimum``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}; got {describe(value)}")
    return int(value)


def rng_seed(value: object, name: str = "seed") -> int | None:
    """Return a seed of ``numpy.random.default_rng``: None or an integer >= 0 (bools refused).

    Check it whether or not anything is drawn with it, so that a bad seed is refused
    on every call and not only on those that happen to draw.

    Parameters
    ----------
    value : int or None
        The seed.
    name : str
        Name of the argument in error messages.

    Returns
    -------
    int or None
        ``value`` as an int, or None.

    Raises
    ------
    TypeError
        If ``value`` is neither None nor an integer (a bool, a float, text, a
        ``numpy.random.Generator``).
    ValueError
        If ``value`` is a negative integer.

    Examples
    --------
    >>> from resetlab._validate import rng_seed
    >>> rng_seed(7), rng_seed(None)
    (7, None)
    >>> rng_seed(-1)
    Traceback (most recent call last):
    ...
    ValueError: seed must be None or an integer >= 0; got -1
    """
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be None or an integer >= 0; got {describe(value)}")
    if value < 0:
        raise ValueError(f"{name} must be None or an integer >= 0; got {value!r}")
    return int(value)


def sample_counts(n: ArrayLike, what: str) -> NDArray[np.int64]:
    """Round sample counts computed in floating point to integers, refusing huge ones.

    ``np.rint(x).astype(int)`` turns an infinite or huge ``x`` (a duration over a
    tiny ``dt``) into an arbitrary integer without a word; here every count must be
    finite and at most :data:`MAX_SAMPLES`.

    Parameters
    ----------
    n : array_like of float
        The counts before rounding (e.g. ``duration / dt``), >= 0.
    what : str
        What the counts are, for the message (e.g. ``'the samples in duration/dt'``).

    Returns
    -------
    ndarray of int64
        ``rint(n)``, the shape of ``n``.

    Raises
    ------
    ValueError
        If a count is not finite or above :data:`MAX_SAMPLES`.

    Examples
    --------
    >>> from resetlab._validate import sample_counts
    >>> sample_counts([2.4, 2.6], "samples").tolist()
    [2, 3]
    >>> sample_counts(1e300, "duration/dt")
    Traceback (most recent call last):
    ...
    ValueError: duration/dt must be finite and at most 2**53; got 1e+300
    """
    x = np.asarray(n, dtype=float)
    bad = ~np.isfinite(x) | (np.abs(x) > MAX_SAMPLES)
    if np.any(bad):
        raise ValueError(f"{what} must be finite and at most 2**53; got {float(x[bad].flat[0])!r}")
    return np.rint(x).astype(np.int64)
