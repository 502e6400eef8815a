"""Block contents as hashable keys, for the caches of the loop and of the simulator.

Shared by :mod:`resetlab.loop` (the remembered block responses of a
:class:`~resetlab.loop.ResetLoop`) and :mod:`resetlab.sim.discrete` (the remembered
discretisations): a key on what a block holds, not on its ``id``, so that a reassigned or
changed block is never served from a stale entry. Written by hand: python-control's systems
are not hashable.
"""

from __future__ import annotations

import control as ct
import numpy as np

from .plant import DelayedPlant, ModalPlant
from .reset import ResetElement

__all__ = ["fingerprint"]


def fingerprint(obj: object) -> tuple | None:
    """The contents of a block as a hashable key, or None if its type is not known here.

    Known: None, numpy arrays, python-control's ``TransferFunction`` and ``StateSpace``,
    :class:`~resetlab.plant.ModalPlant`, :class:`~resetlab.plant.DelayedPlant` and
    :class:`~resetlab.reset.ResetElement` (exact types). Keys on contents, not on ``id``:
    a loop's attributes can be reassigned and python-control's arrays changed in place.

    Parameters
    ----------
    obj : object
        A block of a loop.

    Returns
    -------
    tuple or None
        A hashable key of its contents; None for a type not known here (not remembered).
    """
    if obj is None:
        return ("none",)
    if isinstance(obj, np.ndarray):
        return ("array", obj.dtype.str, obj.shape, obj.tobytes())
    kind = type(obj)
    if kind is ct.TransferFunction:
        arrays = [np.asarray(a) for rows in (obj.num_array, obj.den_array) for a in rows.flat]
        return ("tf", repr(obj.dt), obj.ninputs, obj.noutputs,
                tuple(fingerprint(a) for a in arrays))
    if kind is ct.StateSpace:
        return ("ss", repr(obj.dt)) + tuple(fingerprint(np.asarray(a))
                                            for a in (obj.A, obj.B, obj.C, obj.D))
    if kind is ResetElement:  # frozen, read-only arrays
        return ("reset", repr(obj.D_R)) + tuple(fingerprint(a)
                                                for a in (obj.A_R, obj.B_R, obj.C_R, obj.A_rho))
    if kind is ModalPlant:  # frozen, floats only (the provenance does not enter)
        return ("modal", repr((obj.gain, obj.delay, obj.omega_lag,
                               [(m.omega, m.zeta, m.residue) for m in obj.modes])))
    if kind is DelayedPlant:  # keyed on its system's contents and its delay
        inner = fingerprint(obj.system)
        return None if inner is None else ("delayed", repr(obj.delay), inner)
    return None
