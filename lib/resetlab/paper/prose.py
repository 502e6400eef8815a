"""Words for the notebooks' formatted prose: the sentences they build from their results.

Written by hand: what reads right in the paper's English ("Cases 1-4 and 6") has no library.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["cases_text", "value_range"]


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


def value_range(values: Iterable[float], fmt: str = ".0f", unit: str = "") -> str:
    """The range of ``values`` as text; one value if its ends agree to the digits shown.

    Parameters
    ----------
    values : iterable of float
        The values (at least one).
    fmt : str
        Their format (``format`` spec, e.g. ``".1f"``).
    unit : str
        Their unit, appended after a space (none when empty).

    Returns
    -------
    str
        ``"12-47 dB"``, ``"0.62"``.

    Raises
    ------
    ValueError
        If ``values`` is empty.

    Examples
    --------
    >>> from resetlab.paper.prose import value_range
    >>> value_range([47.2, 12.1, 30.0], unit="dB"), value_range([0.621, 0.6249], ".2f")
    ('12-47 dB', '0.62')
    """
    vals = list(values)
    if not vals:
        raise ValueError("values must hold at least one value; got none")
    a, b = f"{min(vals):{fmt}}", f"{max(vals):{fmt}}"
    text = a if a == b else f"{a}-{b}"
    return f"{text} {unit}" if unit else text
