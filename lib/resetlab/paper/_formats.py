"""How a scorecard's values are printed, shared by its text table (:mod:`resetlab.paper.scorecard`)
and the report's tables (:mod:`resetlab.paper.report_scorecard`), which must show the same
digits. A module of its own so that the report formats cards without importing the scorecard
(and python-control with it).
"""

from __future__ import annotations

import math

__all__ = ["CARD_FORMATS", "format_card_value"]

#: Digits per unit of a card's value (others: four significant digits).
CARD_FORMATS = {"Hz": "{:.1f}", "deg": "{:.1f}", "dB": "{:.2f}", "um": "{:.4f}", "1": "{:.3g}"}


def format_card_value(value: float, unit: str) -> str:
    """A card's value with the digits of its unit (``"nan"``/``"inf"`` as Python prints them).

    Parameters
    ----------
    value : float
        The value.
    unit : str
        Its unit (``Hz``, ``deg``, ``dB``, ``um`` or ``1``; others: 4 significant digits).

    Returns
    -------
    str

    Examples
    --------
    >>> from resetlab.paper._formats import format_card_value
    >>> format_card_value(305.94, "Hz"), format_card_value(6.612, "dB"), format_card_value(2.0, "1")
    ('305.9', '6.61', '2')
    """
    if not math.isfinite(value):
        return f"{value}"
    return CARD_FORMATS.get(unit, "{:.4g}").format(value)
