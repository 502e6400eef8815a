"""Reliability of the reset instants: the metrics ``sigma_t`` and ``sigma_d``.

In the pseudo-sensitivity analysis of a reset loop the reset trigger ``q`` over one
period of a sinusoidal reference is rebuilt from its odd harmonics ``c_n``,
``q(theta) = sum_n |c_n| sin(n theta + angle c_n)``; the describing-function analysis
assumes instead its first harmonic ``q1(theta) = |c_1| sin(theta + angle c_1)``, which
resets exactly twice per period, half a period apart. Two metrics say how far the
actual resets are from that assumption [Hosseini2026r]:

- ``sigma_t``, the reset-instant deviation: the spread between ``q1``'s zero crossing
  and ``q``'s crossings in the same half period, as a fraction of half a period (0:
  the resets happen where the analysis assumes them);
- ``sigma_d``, the reset-value reliability: with one crossing per half period,
  ``1 - Delta/||q||_inf`` where ``Delta`` is the smallest ``|q|`` at a local extremum
  of ``q`` pointing towards zero (a near-crossing: noise could add two resets), 0 if
  there is none; with several crossings, ``1 + Delta/||q||_inf`` where ``Delta`` is the
  largest ``|q|`` at a bump of ``q`` between the crossings (how far from merging into
  one). Below 1: two resets per period, more reliable the smaller; above 1: multiple
  resets.

Both are fractions, not percent (the TU Delft reset-control toolbox reports them in
percent). Written by hand: no library has them. The evaluation is a compiled loop over
frequencies (one period rebuilt at a time from a sine/cosine basis built once, as
:mod:`resetlab.loop` counts the trigger's crossings), so the pseudo-sensitivity's tens
of thousands of frequencies never become a (frequencies x samples) array.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._crossings import periodic_crossings
from ._validate import count, describe

__all__ = ["TriggerReliability", "trigger_reliability"]


@dataclass(frozen=True)
class TriggerReliability:
    """Reset-instant reliability metrics of a trigger at each frequency.

    Returned by :func:`trigger_reliability`. The arrays are read-only.

    Attributes
    ----------
    sigma_t : ndarray
        Spread between the first harmonic's zero crossing and the trigger's crossings
        in the same half period, as a fraction of half a period [-] (0 to 1; the
        toolbox's percent divided by 100). Resolution one sample, ``2/samples``.
    sigma_d : ndarray
        Reset-value reliability [-]: in ``[0, 1)`` with two resets per period (0: no
        near-crossing), above 1 with multiple resets.
    defined : ndarray of bool
        Where both metrics are defined. ``sigma_d`` (and only there) is NaN where it
        is undefined: with several crossings in the half period and no bump of the kind
        the definition takes between them. Both are NaN where the first harmonic is
        identically zero (no reference crossing) or the half period holds no crossing
        of ``q1`` or of ``q`` (possible only within a sample of its ends: a trigger
        shifted by a quarter period, or a very coarse sampling). No other NaN occurs.
    crossings : ndarray of int
        Zero crossings of ``q`` per period (the resets per period), counted as
        :func:`resetlab.signals.count_sign_changes` counts them with ``periodic=True``
        (exact zeros carry the sign before them, around the period).
    """

    sigma_t: NDArray[np.float64]
    sigma_d: NDArray[np.float64]
    defined: NDArray[np.bool_]
    crossings: NDArray[np.int_]


# compiled on first use (and cached on disk): importing the library compiles nothing
@numba.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _reliability(coef, basis, sigma_t, sigma_d, crossings):  # pragma: no cover - compiled
    """Per row ``i`` of ``coef`` (``Re c_1, Im c_1, Re c_3, Im c_3, ...``) against the rows
    of ``basis`` (``sin theta, cos theta, sin 3 theta, ...``): ``sigma_t[i]``,
    ``sigma_d[i]`` (NaN where undefined) and ``crossings[i]``."""
    m, h2 = coef.shape
    n = basis.shape[1]
    q = np.empty(n)
    q1 = np.empty(n)
    dq = np.empty(n)
    for i in range(m):
        for k in range(n):
            q1[k] = coef[i, 0] * basis[0, k] + coef[i, 1] * basis[1, k]
            q[k] = q1[k]
        for j in range(2, h2):
            c = coef[i, j]
            if c != 0.0:
                for k in range(n):
                    q[k] += c * basis[j, k]
        crossings[i] = periodic_crossings(q)
        sigma_t[i] = np.nan
        sigma_d[i] = np.nan
        # the half period of q1 between its maximum and minimum, in index order
        hi1 = 0
        lo1 = 0
        for k in range(1, n):
            if q1[k] > q1[hi1]:
                hi1 = k
            if q1[k] < q1[lo1]:
                lo1 = k
        if q1[hi1] == q1[lo1]:
            continue  # q1 identically zero: no nominal crossing
        w0 = min(hi1, lo1)
        w1 = max(hi1, lo1)
        k1 = -1
        for k in range(w0 + 1, w1):
            if q1[k] * q1[k - 1] <= 0.0:
                k1 = k
                break
        first = -1
        last = -1
        nc = 0
        flagged = False
        for k in range(w0 + 1, w1):
            flag = q[k] * q[k - 1] <= 0.0
            if flag and not flagged:  # adjacent flags (an exact zero) are one crossing
                nc += 1
                last = k
                if first < 0:
                    first = k
            flagged = flag
        if k1 < 0 or nc == 0:
            continue
        a = min(k1, first)
        b = max(k1, last)
        sigma_t[i] = (b - a) / (n / 2.0)
        sigma_d[i] = _value_reliability(q, q1, dq, nc, a, b)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _value_reliability(q, q1, dq, nc, a, b):  # pragma: no cover - compiled
    """``sigma_d`` of one period: ``nc`` crossings of ``q`` in the half period, the group
    (with ``q1``'s crossing) spanning samples ``a..b``. Derivatives as numpy.gradient."""
    n = q.size
    big = 0.0
    top = 0
    bottom = 0
    for k in range(n):
        big = max(big, abs(q[k]))
        if q[k] > q[top]:
            top = k
        if q[k] < q[bottom]:
            bottom = k
    dq[0] = q[1] - q[0]
    dq[n - 1] = q[n - 1] - q[n - 2]
    for k in range(1, n - 1):
        dq[k] = 0.5 * (q[k + 1] - q[k - 1])
    if nc == 1:  # two resets per period: near-crossings between the extremes of q
        s0, s1 = min(top, bottom), max(top, bottom)
    else:  # multiple resets: bumps between the crossings
        s0, s1 = a, b
    s0 = max(s0, 1)
    s1 = min(s1, n - 2)
    delta = -1.0
    flagged = False
    for k in range(s0, s1 + 1):
        flag = dq[k] * dq[k - 1] <= 0.0
        if flag and not flagged:  # a stationary point (adjacent flags are one)
            ddq = 0.5 * (dq[k + 1] - dq[k - 1])
            if nc == 1:
                if q[k] * ddq > 0.0:  # an extremum pointing towards zero
                    delta = abs(q[k]) if delta < 0.0 else min(delta, abs(q[k]))
            else:
                dq1 = 0.5 * (q1[k + 1] - q1[k - 1])
                if q[k] * ddq < 0.0 and dq1 * ddq > 0.0:
                    delta = max(delta, abs(q[k]))
        flagged = flag
    if nc == 1:
        return 0.0 if delta < 0.0 else 1.0 - delta / big
    return np.nan if delta < 0.0 else 1.0 + delta / big


def _odd_orders(orders: ArrayLike) -> NDArray[np.int_]:
    """``orders`` as a 1-D int array ``1, 3, 5...`` (odd, increasing, starting at 1)."""
    try:
        arr = np.asarray(orders) if not isinstance(orders, str | bytes) else None
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.dtype.kind not in "iu" or arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"orders must be a non-empty 1-D array of integers (the odd "
                         f"harmonic orders 1, 3, 5, ...); got {describe(orders)}")
    arr = arr.astype(int)
    if arr[0] != 1 or np.any(arr % 2 == 0) or np.any(np.diff(arr) <= 0):
        raise ValueError(f"orders must be odd, increasing and start at 1 (1, 3, 5, ...); "
                         f"got {describe(arr.tolist())}")
    return arr


def _harmonics(c_q: ArrayLike, rows: int) -> NDArray[np.complex128]:
    """``c_q`` as a finite complex (rows, m) array, m >= 1."""
    try:
        arr = np.asarray(c_q) if not isinstance(c_q, str | bytes) else None
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.dtype.kind not in "iufc":
        raise TypeError(f"c_q must be complex harmonics; got {describe(c_q)}")
    if arr.ndim != 2 or arr.shape[0] != rows or arr.shape[1] == 0:
        raise ValueError(f"c_q must have shape (len(orders), frequencies) = ({rows}, m) "
                         f"with m >= 1; got shape {arr.shape}")
    arr = arr.astype(complex)
    bad = ~np.isfinite(arr)
    if np.any(bad):
        i = tuple(int(j) for j in np.argwhere(bad)[0])
        raise ValueError(f"c_q must be finite; got {arr[i]!r} at index {i} "
                         f"({int(bad.sum())} bad value(s) of {arr.size})")
    return arr


def trigger_reliability(c_q: ArrayLike, orders: ArrayLike, samples_per_period: int = 1024
                        ) -> TriggerReliability:
    """Reset-instant reliability ``sigma_t``, ``sigma_d`` of a trigger from its harmonics.

    On ``theta_k = 2 pi k/N``, ``k = 0..N-1`` (``N = samples_per_period``), the trigger
    ``q = sum_n |c_n| sin(n theta + angle c_n)`` and its first harmonic ``q1`` are
    rebuilt. In the half period strictly between the maximum and the minimum of
    ``q1`` (by index), ``k1`` is ``q1``'s zero crossing and ``K`` the set of ``q``'s
    (a crossing at ``k``: ``q[k] q[k-1] <= 0``, adjacent ones merged), and
    ``sigma_t = (max(k1, K) - min(k1, K))/(N/2)``. With ``||q||_inf = max |q|`` and
    the derivatives by central differences (numpy.gradient): if ``K`` holds one
    crossing, ``Delta`` is the smallest ``|q|`` at a stationary point of ``q`` between
    its maximum and minimum with ``q q'' > 0`` and ``sigma_d = 1 - Delta/||q||_inf``
    (0 if there is none); if ``K`` holds several, ``Delta`` is the largest ``|q|`` at a
    stationary point between ``min(k1, K)`` and ``max(k1, K)`` with ``q q'' < 0`` and
    ``q1' q'' > 0``, and ``sigma_d = 1 + Delta/||q||_inf`` (NaN if there is none).

    Parameters
    ----------
    c_q : array_like of complex, (len(orders), m)
        Harmonics of the trigger [any unit], ``c_n`` with
        ``q(theta) ~ |c_n| sin(n theta + angle c_n)``, one column per frequency;
        finite, at least one column.
    orders : array_like of int, 1-D
        The harmonic orders of the rows: odd, increasing, the first 1.
    samples_per_period : int
        Samples ``N`` of the rebuilt period, at least four per period of the highest
        order (``4 max(orders)``).

    Returns
    -------
    TriggerReliability
        ``sigma_t``, ``sigma_d`` and ``defined`` (length ``m``), and the crossings of
        ``q`` per period.

    Raises
    ------
    TypeError
        If ``c_q`` is not numeric.
    ValueError
        If ``orders`` is not odd and increasing from 1, ``c_q`` does not have one row
        per order and at least one column or is not finite, or ``samples_per_period``
        is not an integer >= ``4 max(orders)``.

    Notes
    -----
    The definitions of [Hosseini2026r] on a sampled period, as fractions (the toolbox
    prints percent). ``sigma_t`` is resolved to one sample, ``2/N`` of half a period;
    ``sigma_d`` to the change of ``q`` over a sample near an extremum. The half period
    of ``q``'s extremes and that of ``q1``'s may be different halves of the period:
    the trigger of odd harmonics satisfies ``q(theta + pi) = -q(theta)``, so both
    hold the same crossings and extrema up to sign.

    References
    ----------
    .. [Hosseini2026r] A. Hosseini, D. Kostic and S. H. HosseinNia, "Reliability
       Assessment and Performance Enhancement of Reset Control Systems",
       arXiv:2606.21431 (2026).

    Examples
    --------
    A pure sinusoid resets where its first harmonic says (``sigma_t = sigma_d = 0``); a
    third harmonic ``0.5 cos(3 theta)`` moves the crossing by a tenth of half a period
    and adds a near-crossing; ``3 sin(3 theta)`` makes six resets per period:

    >>> import numpy as np
    >>> from resetlab.reliability import trigger_reliability
    >>> c_q = np.array([[1.0, 1.0, 1.0], [0.0, 0.5j, 3.0]])
    >>> rel = trigger_reliability(c_q, [1, 3])
    >>> rel.sigma_t.round(3).tolist(), rel.sigma_d.round(3).tolist()
    ([0.0, 0.1, 0.732], [0.0, 0.762, 2.0])
    >>> rel.crossings.tolist(), rel.defined.tolist()
    ([2, 2, 6], [True, True, True])
    """
    orders = _odd_orders(orders)
    c = _harmonics(c_q, orders.size)
    n = count(samples_per_period, "samples_per_period", 4 * int(orders[-1]))
    theta = 2 * np.pi * np.arange(n) / n
    arg = orders[:, None] * theta[None, :]
    basis = np.empty((2 * orders.size, n))
    basis[0::2], basis[1::2] = np.sin(arg), np.cos(arg)
    coef = np.empty((c.shape[1], 2 * orders.size))
    coef[:, 0::2], coef[:, 1::2] = c.real.T, c.imag.T
    m = c.shape[1]
    sigma_t, sigma_d = np.empty(m), np.empty(m)
    crossings = np.empty(m, dtype=np.int64)
    _reliability(coef, basis, sigma_t, sigma_d, crossings)
    defined = np.isfinite(sigma_d)
    out = (sigma_t, sigma_d, defined, crossings.astype(int))
    for arr in out:
        arr.setflags(write=False)
    return TriggerReliability(*out)
