"""The paper's time-domain and experimental claims, each checked by code with a verdict.

Companion of :mod:`resetlab.claims` for the claims checked on simulated time
responses: multiple resets at 80 Hz (Sec. IV-B/C, Fig. 6), the RMS tracking
errors of Table VII (Sec. V-B), and the order of the measured crossovers of
Cases 4 and 5 (Table VI). Every function returns a
:func:`resetlab.expected.claim` row (value 1 when the claim holds) whose note
states the numbers; each threshold is stated in the docstring and was fixed
before the comparison. Where the paper's wording admits several readings,
the criterion is one the paper's own printed numbers satisfy (the claim is
the paper's reading of its own data), so a failure here is a failure of the
reproduction, not of the wording.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .expected import ResultRow, claim
from .units import rad_to_hz

__all__ = [
    "resets_above_two",
    "resets_exactly_two",
    "rms_below_baseline",
    "rms_lower_with_lead",
    "shaping_lowers_rms",
    "crossover_order",
]

#: Slack on the count "two resets per period" (a mean over whole periods, exact in steady state).
_COUNT_TOL = 1e-9


def _resets_note(simulated: Mapping[int, float], predicted: Mapping[int, float] | None,
                 cases: Sequence[int]) -> str:
    parts = []
    for k in cases:
        pred = "" if predicted is None else f" (pseudo-sensitivity predicts {predicted[k]:g})"
        parts.append(f"case {k}: {simulated[k]:.3g} resets/period simulated{pred}")
    return "; ".join(parts)


def resets_above_two(simulated: Mapping[int, float], cases: Sequence[int], f_hz: float,
                     label: str, predicted: Mapping[int, float] | None = None) -> ResultRow:
    """Claim (Sec. IV-B, Fig. 6 top): more than two resets per period at ``f_hz``.

    ``simulated`` maps case -> mean number of resets per period of the
    steady-state sinusoidal response (whole periods, simulated loop). Holds
    when every case of ``cases`` has more than two (beyond ``2 + 1e-9``).
    ``predicted`` (the pseudo-sensitivity's N_r) only enters the note.
    """
    ok = all(simulated[k] > 2.0 + _COUNT_TOL for k in cases)
    return claim(f"resets_per_period_above_2_at_{f_hz:g}hz_{label}", ok,
                 _resets_note(simulated, predicted, cases))


def resets_exactly_two(simulated: Mapping[int, float], cases: Sequence[int], f_hz: float,
                       label: str, predicted: Mapping[int, float] | None = None) -> ResultRow:
    """Claim (Sec. IV-C, Fig. 6 bottom): two resets per period at ``f_hz``.

    Holds when every case of ``cases`` has a mean of two resets per
    steady-state period (within 1e-9: over whole periods the count is an
    integer multiple of the number of periods).
    """
    ok = all(abs(simulated[k] - 2.0) <= _COUNT_TOL for k in cases)
    return claim(f"resets_per_period_equal_2_at_{f_hz:g}hz_{label}", ok,
                 _resets_note(simulated, predicted, cases))


def _table(rms: Mapping[int, ArrayLike], f_hz: ArrayLike) -> tuple[dict, np.ndarray]:
    f = np.asarray(f_hz, dtype=float).reshape(-1)
    out = {}
    for k, v in rms.items():
        a = np.asarray(v, dtype=float).reshape(-1)
        if a.shape != f.shape:
            raise ValueError(f"rms[{k}] must hold one value per frequency ({f.size}); "
                             f"got {a.size}")
        out[k] = a
    return out, f


def rms_below_baseline(rms: Mapping[int, ArrayLike], f_hz: ArrayLike, label: str,
                       cases: Sequence[int] = (2, 3, 4, 5, 6, 7)) -> ResultRow:
    """Claim (Sec. V-B): the reset cases have lower RMS tracking error than Case 1.

    ``rms`` maps case -> RMS error at the frequencies ``f_hz``. "A consistent
    reduction" is read as: every case of ``cases`` is strictly below Case 1
    at more than half of the frequencies. (The paper's Table VII satisfies
    this: Case 2 at 7 of 9, with 50 Hz equal and 100 Hz above; the others at
    9 of 9.)
    """
    tab, f = _table(rms, f_hz)
    parts, ok = [], True
    for k in cases:
        below = tab[k] < tab[1]
        ok &= bool(np.count_nonzero(below) > f.size / 2)
        above = ", ".join(f"{x:g}" for x in f[~below]) or "none"
        parts.append(f"case {k}: below case 1 at {np.count_nonzero(below)}/{f.size} "
                     f"(not below at {above} Hz; ratio {np.min(tab[k] / tab[1]):.2f}-"
                     f"{np.max(tab[k] / tab[1]):.2f})")
    return claim(f"rms_below_case1_{label}", ok, "; ".join(parts) + " (required: more than half)")


def rms_lower_with_lead(rms: Mapping[int, ArrayLike], f_hz: ArrayLike, label: str,
                        cases: Sequence[int] = (2, 3, 4, 5)) -> ResultRow:
    """Claim (Sec. V-B): the RMS error improves as the designed phase lead increases.

    ``cases`` are ordered by increasing lead (Cases 2-5: 5, 10, 15, 20 deg).
    Read as a trend, not as strict monotonicity: the largest-lead case is
    strictly below the smallest-lead case at every frequency, and in more
    than half of the comparisons of consecutive cases at each frequency
    (3 pairs x 9 frequencies for Table VII) the case with more lead is not
    above the one with less. (The paper's Table VII satisfies this: Case 5
    below Case 2 at 9 of 9, and 21 of 27 consecutive comparisons, Case 5
    being above Case 4 at 20-300 Hz.)
    """
    tab, f = _table(rms, f_hz)
    first, last = cases[0], cases[-1]
    end_ok = tab[last] < tab[first]
    pairs = list(zip(cases[:-1], cases[1:], strict=True))
    counts = {(a, b): int(np.count_nonzero(tab[b] <= tab[a])) for a, b in pairs}
    total = sum(counts.values())
    ok = bool(np.all(end_ok) and total > len(pairs) * f.size / 2)
    detail = "; ".join(f"case {b} <= case {a} at {n}/{f.size}" for (a, b), n in counts.items())
    return claim(f"rms_lower_with_more_lead_{label}", ok,
                 f"case {last} < case {first} at {np.count_nonzero(end_ok)}/{f.size} (required: "
                 f"all); {detail}; {total}/{len(pairs) * f.size} consecutive comparisons "
                 "(required: more than half)")


def shaping_lowers_rms(rms: Mapping[int, ArrayLike], f_hz: ArrayLike, label: str,
                       pairs: Mapping[int, int] | None = None) -> ResultRow:
    """Claim (Sec. V-B): the shaping filter further reduces the RMS error (6 < 4, 7 < 5).

    ``pairs`` maps a shaped case to its unshaped twin (default ``{6: 4, 7: 5}``).
    Holds when each shaped case is strictly below its twin at more than half
    of the frequencies. (The paper's Table VII: 8 of 9 for both, equal at 1 Hz.)
    """
    tab, f = _table(rms, f_hz)
    pairs = {6: 4, 7: 5} if pairs is None else dict(pairs)
    parts, ok = [], True
    for k, twin in pairs.items():
        below = tab[k] < tab[twin]
        ok &= bool(np.count_nonzero(below) > f.size / 2)
        rel = 100.0 * (tab[k] / tab[twin] - 1.0)
        parts.append(f"case {k} below case {twin} at {np.count_nonzero(below)}/{f.size} "
                     f"(change {rel.min():+.1f} to {rel.max():+.1f} %)")
    return claim(f"shaping_lowers_rms_{label}", ok, "; ".join(parts) +
                 " (required: more than half)")


def crossover_order(omega_b: Mapping[int, float], higher: int, lower: int, label: str
                    ) -> ResultRow:
    """Claim (Table VI): Case ``higher`` has a higher open-loop crossover than Case ``lower``.

    ``omega_b`` maps case -> crossover [rad/s]. Holds when
    ``omega_b[higher] > omega_b[lower]`` (the paper: 325.1 Hz for Case 5 vs
    310.5 Hz for Case 4, with the same linear controller).
    """
    hi, lo = rad_to_hz(omega_b[higher]), rad_to_hz(omega_b[lower])
    return claim(f"omega_b_case{higher}_above_case{lower}_{label}", bool(hi > lo),
                 f"case {higher}: {hi:.1f} Hz, case {lower}: {lo:.1f} Hz "
                 f"(difference {hi - lo:+.1f} Hz)")
