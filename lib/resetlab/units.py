"""Unit conversions at the library's edges.

Inside the library everything is SI with angular frequency in rad/s and
angles in rad. Hz, degrees and dB appear only at the edges (notebook
parameters, CSV files, plot axes, :mod:`resetlab.cases`), always through
these functions. This is the only module where ``2*pi`` appears.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["hz_to_rad", "rad_to_hz", "deg_to_rad", "rad_to_deg", "mag_to_db", "db_to_mag"]

_TWO_PI = 2.0 * np.pi


def hz_to_rad(f_hz: ArrayLike) -> NDArray | float:
    """Frequency [Hz] -> angular frequency [rad/s]."""
    return np.multiply(f_hz, _TWO_PI)


def rad_to_hz(omega: ArrayLike) -> NDArray | float:
    """Angular frequency [rad/s] -> frequency [Hz]."""
    return np.divide(omega, _TWO_PI)


def deg_to_rad(angle_deg: ArrayLike) -> NDArray | float:
    """Angle [deg] -> [rad]."""
    return np.deg2rad(angle_deg)


def rad_to_deg(angle: ArrayLike) -> NDArray | float:
    """Angle [rad] -> [deg]."""
    return np.rad2deg(angle)


def mag_to_db(mag: ArrayLike) -> NDArray | float:
    """Magnitude ratio -> dB (20 log10). Zero magnitude gives -inf, as in python-control."""
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.abs(mag))


def db_to_mag(gain_db: ArrayLike) -> NDArray | float:
    """dB -> magnitude ratio."""
    return np.power(10.0, np.divide(gain_db, 20.0))
