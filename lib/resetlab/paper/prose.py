"""Words for the notebooks' formatted prose: the sentences they build from their results.

Written by hand: what reads right in the paper's English ("Cases 1-4 and 6") has no library.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["cases_text"]


def cases_text(cases: Iterable[int]) -> str:
    """Paper cases in words: runs of three or more as ranges.

    Parameters
    ----------
    cases : iterable of int
        Case numbers, in any order.

    Returns
    -------
    str
        ``"no case"``, ``"Case 2"``, ``"Cases 2 and 3"``, ``"Cases 1-4 and 6"``.

    Examples
    --------
    >>> from resetlab.paper.prose import cases_text
    >>> cases_text([6, 1, 2, 3, 4]), cases_text([2, 3]), cases_text([5]), cases_text([])
    ('Cases 1-4 and 6', 'Cases 2 and 3', 'Case 5', 'no case')
    """
    ks = sorted(cases)
    runs: list[list[int]] = []
    for k in ks:
        if runs and k == runs[-1][-1] + 1:
            runs[-1].append(k)
        else:
            runs.append([k])
    parts = [p for r in runs for p in ([f"{r[0]}-{r[-1]}"] if len(r) > 2 else map(str, r))]
    if not parts:
        return "no case"
    text = ", ".join(parts[:-1]) + (" and " if len(parts) > 1 else "") + parts[-1]
    return ("Case " if len(ks) == 1 else "Cases ") + text
