"""The library's warning classes: filter them as a group, or one kind at a time.

Every warning resetlab raises about its inputs is a :class:`ResetlabWarning` (a
``UserWarning``), so ``warnings.simplefilter("error", resetlab.ResetlabWarning)`` turns
them all into errors and ``"ignore"`` silences them without hiding other libraries'
warnings; a subclass names the kind. This module holds warning classes only.

Examples
--------
>>> import warnings
>>> import resetlab as rl
>>> with warnings.catch_warnings(record=True) as caught:
...     warnings.simplefilter("always")
...     warnings.warn("phase jumps by 180 deg at 120 Hz", rl.DataWarning)
>>> issubclass(caught[0].category, rl.ResetlabWarning), issubclass(rl.DataWarning, UserWarning)
(True, True)
"""

from __future__ import annotations

__all__ = ["ResetlabWarning", "DataWarning", "SamplingWarning"]


class ResetlabWarning(UserWarning):
    """Base class of every warning resetlab raises about what it is given."""


class DataWarning(ResetlabWarning):
    """Measured data the library can use but that look wrong: a result may be wrong.

    E.g. a phase that jumps by about 180 deg between neighbouring points
    (:func:`resetlab.frf.estimate_delay`).
    """


class SamplingWarning(ResetlabWarning):
    """A block is sampled too slowly for its dynamics: its discrete form is distorted.

    E.g. a controller block with a pole, a zero or a notch at or above the Nyquist
    frequency ``pi/dt``, discretised with Tustin (:func:`resetlab.sim.discretise`).
    """
