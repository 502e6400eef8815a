"""The compiled count of a sampled periodic signal's sign changes, shared by the trigger's
reliability (:mod:`resetlab.reliability`) and the loop's prediction of resets per period
(:mod:`resetlab.loop`). Written by hand: numpy counts sign changes of a whole array, not in
a compiled loop over rows.
"""

from __future__ import annotations

import numba

__all__ = ["periodic_crossings"]


# compiled on first use (and cached on disk): importing the library compiles nothing
@numba.njit(cache=True, nogil=True, error_model="numpy")
def periodic_crossings(q):  # pragma: no cover - compiled
    """Sign changes of one sampled period of a signal, counted around the period.

    Exact zeros carry the last non-zero sign (a zero at the first sample takes the sign of
    the period's last non-zero one), so a crossing exactly at a sample counts once.

    Parameters
    ----------
    q : ndarray of float, 1-D
        One period of the signal, sampled.

    Returns
    -------
    int
        The number of sign changes (even).
    """
    n = q.size
    prev = 0.0
    for k in range(n - 1, -1, -1):
        if q[k] != 0.0:
            prev = 1.0 if q[k] > 0.0 else -1.0
            break
    c = 0
    for k in range(n):
        s = 1.0 if q[k] > 0.0 else (-1.0 if q[k] < 0.0 else prev)
        if s * prev < 0.0:
            c += 1
        prev = s
    return c
