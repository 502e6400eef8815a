"""The paper's measures of one loop, one function each, with the notebooks' settings as defaults.

Each quantity the paper reports is measured here, once: the notebooks that reproduce it call
these functions with their parameters (whose defaults are these constants: the notebook tests
check that every notebook's ``parameters`` cell declares the same values), and the scorecard
(:mod:`resetlab.paper.scorecard`) calls them with the defaults, so that a card of a paper case
holds the notebooks' numbers for it by construction.

- **omega_b, PM, GM** (Tables III and VI, ``open_loop``): :func:`margins` on
  :data:`MARGIN_GRID` (10-5000 Hz, 1500 log points; the crossings refined by root finding).
- **omega_c** (Table VI, ``closed_loop``): :func:`bandwidth` on :data:`BANDWIDTH_GRID`
  (1-5000 Hz, 2000 points): ``|T_yr,1|`` leaves +-3 dB.
- **the pseudo-sensitivity and its 80-160 Hz band** (Figs. 5 and 11, ``sensitivity``):
  :func:`pseudo_sensitivity` on :data:`SENSITIVITY_GRID` (1-2000 Hz, 800 points, 250 when
  quick) with the odd harmonics up to :data:`N_HARMONICS`; :func:`band_measures` in
  :data:`BAND_HZ` (peak, log-frequency mean, excess over Case 1 and the share above it).
- **resets per period over 20-300 Hz** (``multiple_reset``): :func:`resets_scan`, simulated
  on :data:`SCAN_GRID` (60 points, 12 when quick; amplitude 1, settle 0.15 s) and predicted
  at the same coherent frequencies.
- **Table VII** (``tracking``): :meth:`resetlab.paper.virtual_stage.VirtualStage.table`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import astuple, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..experiment import MeasuredResponse, measure_responses
from ..loop import PseudoSensitivity, ResetLoop
from ..margins import LoopMargins
from ..signals import log_share, log_widths
from ..sim import DiscreteLoop
from ..units import hz_to_rad, mag_to_db, rad_to_hz
from .cases import SAMPLE_TIME

__all__ = [
    "LogGrid",
    "MARGIN_GRID",
    "BANDWIDTH_GRID",
    "SENSITIVITY_GRID",
    "SCAN_GRID",
    "N_HARMONICS",
    "BAND_HZ",
    "SCAN_AMPLITUDE_UM",
    "SCAN_SETTLE_S",
    "margins",
    "bandwidth",
    "pseudo_sensitivity",
    "BandMeasures",
    "band_measures",
    "ResetsScan",
    "resets_scan",
]


@dataclass(frozen=True)
class LogGrid:
    """A logarithmic frequency grid [Hz], with the number of points of a quick run.

    Parameters
    ----------
    f_min_hz, f_max_hz : float
        First and last frequency [Hz].
    n_points : int
        Number of points.
    n_quick : int, optional
        Number of points when ``quick`` (default: ``n_points``, quick changes nothing).
    """

    f_min_hz: float
    f_max_hz: float
    n_points: int
    n_quick: int | None = None

    def hz(self, quick: bool = False) -> NDArray[np.float64]:
        """The grid [Hz].

        Parameters
        ----------
        quick : bool
            The quick run's number of points.

        Returns
        -------
        ndarray
            ``numpy.geomspace(f_min_hz, f_max_hz, n)``.
        """
        n = self.n_quick if quick and self.n_quick is not None else self.n_points
        return np.geomspace(self.f_min_hz, self.f_max_hz, n)

    def omega(self, quick: bool = False) -> NDArray[np.float64]:
        """The grid [rad/s].

        Parameters
        ----------
        quick : bool
            The quick run's number of points.

        Returns
        -------
        ndarray
            :meth:`hz` in rad/s.
        """
        return hz_to_rad(self.hz(quick))

    def key(self) -> tuple[float, float, int]:
        """``(f_min_hz, f_max_hz, n_points)``, the grid as the notebooks' results record it.

        Returns
        -------
        tuple
        """
        return astuple(self)[:3]


#: Tables III and VI: the crossover searches (open_loop's f_min_hz, f_max_hz, n_points).
MARGIN_GRID = LogGrid(10.0, 5000.0, 1500)
#: Table VI: the bandwidth search (closed_loop's f_min_hz, f_max_hz, n_points).
BANDWIDTH_GRID = LogGrid(1.0, 5000.0, 2000)
#: Figs. 5 and 11: the pseudo-sensitivity (sensitivity's f_min_hz, f_max_hz, n_points).
SENSITIVITY_GRID = LogGrid(1.0, 2000.0, 800, 250)
#: Odd harmonics up to this order in the pseudo-sensitivity (sensitivity's n_harmonics).
N_HARMONICS = 9
#: The band of Sec. IV-B where the unshaped CgLp raises the sensitivity [Hz].
BAND_HZ = (80.0, 160.0)
#: The resets scan (multiple_reset's f_scan_min_hz, f_scan_max_hz, n_scan; 12 when quick).
SCAN_GRID = LogGrid(20.0, 300.0, 60, 12)
#: The scan's sine amplitude [um] and the transient skipped before counting [s]
#: (multiple_reset's amplitude_um and settle_s).
SCAN_AMPLITUDE_UM, SCAN_SETTLE_S = 1.0, 0.15


def margins(loop: ResetLoop, grid: LogGrid = MARGIN_GRID) -> LoopMargins:
    """omega_b, PM and GM of ``L_1`` (Tables III and VI), on ``grid``, refined.

    Parameters
    ----------
    loop : ResetLoop
        The loop (a DualLoop included).
    grid : LogGrid
        The search grid (default :data:`MARGIN_GRID`).

    Returns
    -------
    resetlab.margins.LoopMargins
        :meth:`resetlab.loop.ResetLoop.margins` on the grid.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.measures import margins
    >>> from resetlab.units import rad_to_hz
    >>> round(float(rad_to_hz(margins(paper_case(7)).omega_b)), 1)
    305.9
    """
    return loop.margins(grid.omega())


def bandwidth(loop: ResetLoop, grid: LogGrid = BANDWIDTH_GRID) -> float:
    """omega_c (Table VI): where ``|T_yr,1|`` leaves +-3 dB, on ``grid``, refined [rad/s].

    Parameters
    ----------
    loop : ResetLoop
        The loop (a DualLoop included).
    grid : LogGrid
        The search grid (default :data:`BANDWIDTH_GRID`).

    Returns
    -------
    float
        :meth:`resetlab.loop.ResetLoop.bandwidth` on the grid [rad/s].
    """
    return loop.bandwidth(grid.omega())


def pseudo_sensitivity(loop: ResetLoop, grid: LogGrid = SENSITIVITY_GRID, *,
                       quick: bool = False, n_harmonics: int = N_HARMONICS
                       ) -> tuple[NDArray[np.float64], PseudoSensitivity]:
    """The pseudo-sensitivity of Figs. 5 and 11 on ``grid``, and the grid [Hz].

    Parameters
    ----------
    loop : ResetLoop
        The loop (a DualLoop included).
    grid : LogGrid
        The grid (default :data:`SENSITIVITY_GRID`).
    quick : bool
        The grid's quick number of points.
    n_harmonics : int
        Odd harmonics up to this order (default :data:`N_HARMONICS`).

    Returns
    -------
    f_hz : ndarray
        The grid [Hz].
    ps : resetlab.loop.PseudoSensitivity
        :meth:`resetlab.loop.ResetLoop.pseudo_sensitivity` on it.
    """
    f_hz = grid.hz(quick)
    return f_hz, loop.pseudo_sensitivity(hz_to_rad(f_hz), n_harmonics)


@dataclass(frozen=True)
class BandMeasures:
    """A sensitivity curve in a band, against paper Case 1's (Sec. IV-B, V-A).

    Attributes
    ----------
    peak_db, mean_db : float
        Peak and log-frequency mean (of the dB values) in the band [dB].
    excess_db : float
        Largest dB difference to the baseline in the band [dB] (nan without a baseline).
    share_above : float
        Share of the band, on a log-frequency axis, where the curve is above the baseline
        [-] (nan without a baseline).
    """

    peak_db: float
    mean_db: float
    excess_db: float
    share_above: float


def band_measures(f_hz: ArrayLike, magnitude: ArrayLike, baseline: ArrayLike | None = None,
                  band_hz: tuple[float, float] = BAND_HZ) -> BandMeasures:
    """A magnitude curve's peak and mean in ``band_hz``, and its excess over a baseline.

    The mean weighs each point by its share of the band on a logarithmic frequency axis
    (:func:`resetlab.signals.log_widths`), so that the grid's density does not weigh a part
    of the band more; so does the share above the baseline.

    Parameters
    ----------
    f_hz : array_like
        The increasing grid [Hz].
    magnitude : array_like
        The curve on it (a magnitude, not dB) [-].
    baseline : array_like, optional
        The baseline curve on the same grid (paper Case 1's) [-].
    band_hz : tuple of float
        The band [Hz], both ends included (default :data:`BAND_HZ`).

    Returns
    -------
    BandMeasures

    Raises
    ------
    ValueError
        If the band holds no point of the grid, or the curves' shapes differ from the grid's.
    """
    f = np.asarray(f_hz, dtype=float)
    mag = np.asarray(magnitude, dtype=float)
    if mag.shape != f.shape or (baseline is not None and np.shape(baseline) != f.shape):
        raise ValueError(f"magnitude and baseline must have the grid's shape {f.shape}; got "
                         f"{mag.shape} and {None if baseline is None else np.shape(baseline)}")
    band = (f >= band_hz[0]) & (f <= band_hz[1])
    if not band.any():
        raise ValueError(f"band_hz={band_hz} holds no point of the grid "
                         f"({f.min():g}-{f.max():g} Hz)")
    db = mag_to_db(mag[band])
    if baseline is None:
        excess, share = math.nan, math.nan
    else:
        ex = db - mag_to_db(np.asarray(baseline, dtype=float)[band])
        excess, share = float(ex.max()), log_share(ex > 0, f[band])
    return BandMeasures(float(db.max()), float(np.average(db, weights=log_widths(f[band]))),
                        excess, share)


@dataclass(frozen=True)
class ResetsScan:
    """Resets per period over a frequency scan, simulated and predicted, for one loop.

    Attributes
    ----------
    measured : resetlab.experiment.MeasuredResponse
        The simulated responses, at the scan's coherent frequencies.
    predicted : ndarray
        The pseudo-sensitivity's resets per period at the same frequencies [-].
    linear : bool
        The loop has no reset element.
    """

    measured: MeasuredResponse
    predicted: NDArray[np.int_]
    linear: bool

    @property
    def f_hz(self) -> NDArray[np.float64]:
        """The coherent frequencies measured [Hz]."""
        return rad_to_hz(self.measured.omega)

    @property
    def simulated(self) -> NDArray[np.float64]:
        """Simulated mean resets per period [-]."""
        return self.measured.resets_per_period

    @property
    def share_agreeing(self) -> float:
        """Share of the scan where the two counts agree [-] (nan for a linear loop)."""
        if self.linear:
            return math.nan
        return float(np.mean(np.isclose(self.simulated, self.predicted)))

    @property
    def simulated_band_hz(self) -> tuple[float, float] | None:
        """``(lowest, highest)`` frequency [Hz] with more than two simulated, or None."""
        return _band_of(self.f_hz, self.measured.multiple_resets)

    @property
    def predicted_band_hz(self) -> tuple[float, float] | None:
        """``(lowest, highest)`` frequency [Hz] with more than two predicted, or None."""
        return _band_of(self.f_hz, self.predicted > 2)


def _band_of(f_hz: NDArray, mask: NDArray) -> tuple[float, float] | None:
    sel = f_hz[mask]
    return (float(sel.min()), float(sel.max())) if sel.size else None


def resets_scan(loops: Sequence[ResetLoop], discrete: Sequence[DiscreteLoop] | None = None,
                grid: LogGrid = SCAN_GRID, *, quick: bool = False,
                amplitude_um: float = SCAN_AMPLITUDE_UM, settle_s: float = SCAN_SETTLE_S,
                n_harmonics: int = N_HARMONICS) -> tuple[ResetsScan, ...]:
    """Resets per period of each loop over ``grid``, simulated and predicted.

    Each loop is simulated at 30 us (:data:`resetlab.paper.SAMPLE_TIME`) by
    :func:`resetlab.experiment.measure_responses` (sines of ``amplitude_um`` from rest,
    ``settle_s`` of transient), and its pseudo-sensitivity predicts the count at the same
    coherent frequencies.

    Parameters
    ----------
    loops : sequence of ResetLoop
        The loops (DualLoops included).
    discrete : sequence of DiscreteLoop, optional
        The loops already discretised at the sample time, in the same order (saves the
        discretisation; default: discretised here).
    grid : LogGrid
        The scan (default :data:`SCAN_GRID`).
    quick : bool
        The grid's quick number of points.
    amplitude_um : float
        Sine amplitude [um] (the loop is homogeneous: the counts do not depend on it).
    settle_s : float
        Transient skipped before counting [s].
    n_harmonics : int
        Harmonics of the prediction.

    Returns
    -------
    tuple of ResetsScan
        One per loop.

    Raises
    ------
    ValueError
        If ``discrete`` does not hold one loop per loop.
    """
    loops = list(loops)
    runs = loops if discrete is None else list(discrete)
    if len(runs) != len(loops):
        raise ValueError(f"discrete must hold one DiscreteLoop per loop ({len(loops)}); got "
                         f"{len(runs)}")
    measured = measure_responses(runs, grid.omega(quick), amplitude=amplitude_um,
                                 settle=settle_s, dt=None if discrete else SAMPLE_TIME)
    return tuple(ResetsScan(m, loop.pseudo_sensitivity(m.omega, n_harmonics).resets_per_period,
                            loop.reset is None)
                 for loop, m in zip(loops, measured, strict=True))
