"""Gaussian noise with a given one-sided power spectral density.

Convention: one-sided PSD ``S(f)`` [units^2/Hz] on ``0 < f <= f_N = 1/(2 dt)`` (the
convention of ``scipy.signal.welch`` with ``scaling="density"``), so that the variance is
``int_0^f_N S(f) df``. White noise of standard deviation ``sigma`` sampled at ``dt`` spreads
``sigma^2`` evenly over ``0..f_N``: ``S = 2 sigma^2 dt``.

Method (:func:`noise_from_psd`): seeded white Gaussian noise
``x = numpy.random.default_rng(seed).standard_normal(m)``, ``m`` the next power of two
``>= n``, is shaped in the frequency domain,
``y = irfft(rfft(x) H)``, ``H_k = sqrt(S(f_k)/(2 dt))`` at the bins ``f_k = k/(m dt)``,
``H_0 = 0``, and truncated to ``n`` samples. The ``m`` samples are one period of a
stationary Gaussian process whose spectrum is ``S`` at every bin (circular: its
correlations wrap around the ``m`` samples), with variance
``E[y^2] = df (S(f_1) + ... + S(f_{m/2-1}) + S(f_N)/2)``, ``df = 1/(m dt)``: the midpoint
rule for ``int_{df/2}^{f_N} S(f) df`` (the bins' cells, the Nyquist one half as wide).
For white noise (``S = 2 sigma^2 dt``) ``H_k = sigma`` and ``y`` is ``sigma x`` less
its mean over the ``m`` samples. Below the lowest bin the spectrum is not represented (a finite
record has no slower content); below ``f_min_hz``, if given, it is held at ``S(f_min_hz)``.
This is the construction of [Timmer1995]_ (Gaussian Fourier coefficients scaled by
``sqrt(S)``), drawn through the FFT of white noise so that the draw is numpy's own white
noise for a given seed.

:class:`NoiseSpectrum` is the usual sensor-noise model: white plus flicker,
``S(f) = S_w (1 + (f_c/f)^alpha)``, with its analytic band RMS.

Written by hand, as nothing in use has it: numpy's ``Generator`` draws white noise and
other distributions only; ``scipy.signal`` estimates spectra (``welch``, ``periodogram``)
and designs filters, but has no generator for a prescribed PSD (a rational filter cannot
make 1/f exactly); the ``colorednoise`` package on PyPI (``powerlaw_psd_gaussian``, after
[Timmer1995]_) makes pure power laws ``1/f^beta`` normalised to unit variance, not a given
PSD in absolute units, and would be a new dependency for one function.

References
----------
.. [Timmer1995] J. Timmer and M. Koenig, "On generating power law noise", Astron.
   Astrophys. 300, 707-710 (1995).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import KW_ONLY, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import count, describe, finite_scalar, positive_scalar

__all__ = ["NoiseSpectrum", "noise_from_psd"]


def _seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0 (numpy.random.default_rng(seed)); "
                         f"got {describe(seed)}")
    return int(seed)


def _shaping(psd: Callable[[NDArray[np.float64]], ArrayLike], m: int, dt: float,
             f_min_hz: float | None) -> NDArray[np.float64]:
    """``H_k = sqrt(S(f_k)/(2 dt))`` at the ``m/2 + 1`` bins of ``rfft`` (``H_0 = 0``)."""
    f = np.fft.rfftfreq(m, dt)[1:]
    if f_min_hz is not None:
        f = np.maximum(f, f_min_hz)
    try:
        s = np.asarray(psd(f.copy()), dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"psd must return real numbers [units^2/Hz]; calling it on "
                        f"{f.size} frequencies [Hz] raised {exc!r}") from exc
    if s.shape != f.shape:
        raise ValueError(f"psd must return one value per frequency, shape {f.shape} (e.g. "
                         f"1e-6 + 0 * f_hz for a constant); got shape {s.shape}")
    bad = ~np.isfinite(s) | (s < 0)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"psd must be finite and >= 0 [units^2/Hz]; got {float(s[i])!r} at "
                         f"f = {float(f[i])!r} Hz ({int(bad.sum())} bad value(s) of {s.size})")
    return np.sqrt(np.r_[0.0, s] / (2.0 * dt))


def noise_from_psd(psd: Callable[[NDArray[np.float64]], ArrayLike], n_samples: int,
                   dt: float, *, seed: int, f_min_hz: float | None = None
                   ) -> NDArray[np.float64]:
    """Draw a real Gaussian sequence whose one-sided PSD is ``psd(f_hz)``.

    Seeded white noise shaped in the frequency domain (the module's docstring gives the
    method and the exact variance): FFT length ``m``, the next power of two
    ``>= n_samples``; the DC bin 0; ``psd`` evaluated once, on the bins
    ``f_k = k/(m dt)``, ``k = 1..m/2`` (below ``f_min_hz`` at ``f_min_hz``).

    Parameters
    ----------
    psd : callable
        ``psd(f_hz) -> S`` [units^2/Hz]: one-sided PSD at an array of frequencies [Hz]
        (all > 0), one finite value >= 0 per frequency; e.g. a :class:`NoiseSpectrum`.
    n_samples : int
        Length of the sequence, >= 2.
    dt : float
        Sample time [s], > 0.
    seed : int
        Seed of ``numpy.random.default_rng``, an integer >= 0 (keyword-only).
    f_min_hz : float, optional
        Below this frequency [Hz] the PSD is held at ``psd(f_min_hz)``; > 0 and at most
        the Nyquist frequency ``1/(2 dt)``. Default: no hold (the lowest bin is
        ``1/(m dt)``).

    Returns
    -------
    ndarray
        ``n_samples`` samples [units].

    Raises
    ------
    TypeError
        If ``psd`` is not callable or does not return real numbers, or a scalar argument
        is not a real number.
    ValueError
        If ``psd`` does not return one finite value >= 0 per frequency (the message
        names the first bad frequency), ``n_samples`` is not an integer >= 2, ``dt``
        is not > 0, ``seed`` is not an integer >= 0, or ``f_min_hz`` is not in
        ``(0, 1/(2 dt)]``.

    Examples
    --------
    White noise of RMS 0.3 at 30 us has the PSD ``2 (0.3)^2 30e-6``; its draw is
    numpy's white noise of the same seed, less its mean:

    >>> import numpy as np
    >>> from resetlab.noise import noise_from_psd
    >>> dt = 30e-6
    >>> y = noise_from_psd(lambda f: 2 * 0.3**2 * dt + 0 * f, 4096, dt, seed=1)
    >>> x = 0.3 * np.random.default_rng(1).standard_normal(4096)
    >>> bool(np.allclose(y, x - x.mean(), rtol=0, atol=1e-14))
    True
    """
    if not callable(psd):
        raise TypeError(f"psd must be callable, psd(f_hz) -> PSD [units^2/Hz]; got "
                        f"{describe(psd)}")
    n = count(n_samples, "n_samples", 2)
    step = positive_scalar(dt, "dt", unit="s")
    rng = np.random.default_rng(_seed(seed))
    if f_min_hz is not None:
        f_min_hz = positive_scalar(f_min_hz, "f_min_hz", unit="Hz")
        if f_min_hz > 0.5 / step:
            raise ValueError(f"f_min_hz must be at most the Nyquist frequency 1/(2 dt) = "
                             f"{0.5 / step!r} Hz; got {f_min_hz!r}")
    m = 1 << (n - 1).bit_length()
    h = _shaping(psd, m, step, f_min_hz)
    x = rng.standard_normal(m)
    return np.fft.irfft(np.fft.rfft(x) * h, m)[:n]


@dataclass(frozen=True)
class NoiseSpectrum:
    """White plus flicker noise, ``S(f) = S_w (1 + (f_c/f)^alpha)``: a one-sided PSD.

    ``S_w = 2 white_std^2 dt`` [units^2/Hz] is the white level whose RMS over
    ``0..1/(2 dt)`` is ``white_std``; ``f_c`` (``flicker_corner_hz``) is where the flicker
    part equals it (0: white only). Calling the object evaluates ``S``, so it is a
    ``psd`` for :func:`noise_from_psd`.

    Parameters
    ----------
    white_std : float
        RMS of the white part over ``0..1/(2 dt)`` [units], > 0.
    dt : float
        Sample time that ``white_std`` refers to [s], > 0 (keyword-only). The spectrum is
        absolute: drawn at another sample time ``dt'``, its white part has the RMS
        ``white_std sqrt(dt/dt')``.
    flicker_corner_hz : float
        Corner ``f_c`` of the flicker part [Hz], >= 0 (keyword-only).
    alpha : float
        Exponent of the flicker part [-], > 0 (1: 1/f noise) (keyword-only).

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If ``white_std`` or ``dt`` is not > 0, ``flicker_corner_hz`` is negative or
        ``alpha`` is not > 0.

    Examples
    --------
    0.3 nm of white noise at 30 us with a 1/f corner at 1 Hz (in um):

    >>> from resetlab.noise import NoiseSpectrum
    >>> spec = NoiseSpectrum(3e-4, dt=30e-6, flicker_corner_hz=1.0)
    >>> spec.white_psd, spec.nyquist_hz
    (5.4e-12, 16666.666666666668)
    >>> [f"{v:.3e}" for v in spec([0.1, 1.0, 10.0])]
    ['5.940e-11', '1.080e-11', '5.940e-12']
    >>> round(spec.rms(0.1) * 1e3, 4), round(float(spec.sample(2**16, 7).std()) * 1e3, 3)
    (0.3001, 0.3)
    """

    white_std: float
    _: KW_ONLY
    dt: float
    flicker_corner_hz: float = 0.0
    alpha: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "white_std", positive_scalar(self.white_std, "white_std",
                                                              unit="units"))
        object.__setattr__(self, "dt", positive_scalar(self.dt, "dt", unit="s"))
        fc = finite_scalar(self.flicker_corner_hz, "flicker_corner_hz")
        if fc < 0:
            raise ValueError(f"flicker_corner_hz must be >= 0 [Hz]; got {fc!r}")
        object.__setattr__(self, "flicker_corner_hz", fc)
        object.__setattr__(self, "alpha", positive_scalar(self.alpha, "alpha", unit="-"))

    @property
    def white_psd(self) -> float:
        """The white level ``S_w = 2 white_std^2 dt`` [units^2/Hz]."""
        return 2.0 * self.white_std**2 * self.dt

    @property
    def nyquist_hz(self) -> float:
        """The Nyquist frequency ``1/(2 dt)`` of the sample time [Hz]."""
        return 0.5 / self.dt

    def __call__(self, f_hz: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the PSD ``S(f) = S_w (1 + (f_c/f)^alpha)``.

        Parameters
        ----------
        f_hz : array_like
            Frequencies [Hz], finite and > 0 (>= 0 without flicker), any shape.

        Returns
        -------
        ndarray
            ``S(f)`` [units^2/Hz], the shape of ``f_hz``.

        Raises
        ------
        TypeError
            If ``f_hz`` is not numeric.
        ValueError
            If a frequency is not finite or not > 0 (< 0 without flicker).
        """
        f = self._frequencies(f_hz)
        if self.flicker_corner_hz == 0:
            return np.full(f.shape, self.white_psd)
        return self.white_psd * (1.0 + (self.flicker_corner_hz / f) ** self.alpha)

    def _frequencies(self, f_hz: ArrayLike) -> NDArray[np.float64]:
        try:
            f = np.asarray(f_hz, dtype=float) if not isinstance(f_hz, str | bytes) else None
        except (TypeError, ValueError):
            f = None
        if f is None:
            raise TypeError(f"f_hz must be real numbers [Hz]; got {describe(f_hz)}")
        if self.flicker_corner_hz > 0:
            bad, allowed = ~np.isfinite(f) | (f <= 0), "> 0 (the flicker part diverges at 0)"
        else:
            bad, allowed = ~np.isfinite(f) | (f < 0), ">= 0"
        if np.any(bad):
            raise ValueError(f"f_hz must be finite and {allowed} [Hz]; got "
                             f"{float(f[bad].flat[0])!r}")
        return f

    def rms(self, f_lo_hz: float, f_hi_hz: float | None = None) -> float:
        """The analytic RMS of the noise in the band ``[f_lo, f_hi]``: ``sqrt(int S df)``.

        ``int S = S_w ((f_hi - f_lo) + f_c^alpha F)`` with ``F = ln(f_hi/f_lo)`` for
        ``alpha = 1`` and ``(f_hi^(1-alpha) - f_lo^(1-alpha))/(1 - alpha)`` otherwise.

        Parameters
        ----------
        f_lo_hz : float
            Lower band edge [Hz], >= 0 (> 0 if the flicker part diverges at 0: a corner
            > 0 with ``alpha >= 1``).
        f_hi_hz : float, optional
            Upper band edge [Hz], > ``f_lo_hz`` (default: the Nyquist frequency).

        Returns
        -------
        float
            The band RMS [units].

        Raises
        ------
        TypeError
            If a band edge is not a real number.
        ValueError
            If the band is empty or reversed, or starts at 0 where the integral diverges.

        Examples
        --------
        Over 1-10 Hz, ``sqrt(S_w (9 + 10 ln 10))`` with ``S_w = 2e-3``; white alone over
        the whole band, ``white_std``:

        >>> from resetlab.noise import NoiseSpectrum
        >>> round(NoiseSpectrum(1.0, dt=1e-3, flicker_corner_hz=10.0).rms(1.0, 10.0), 6)
        0.253084
        >>> round(NoiseSpectrum(1.0, dt=1e-3).rms(0.0), 12)
        1.0
        """
        lo = finite_scalar(f_lo_hz, "f_lo_hz")
        hi = self.nyquist_hz if f_hi_hz is None else finite_scalar(f_hi_hz, "f_hi_hz")
        if lo < 0 or hi <= lo:
            raise ValueError(f"the band must satisfy 0 <= f_lo_hz < f_hi_hz [Hz]; got "
                             f"f_lo_hz={lo!r}, f_hi_hz={hi!r}")
        flicker = 0.0
        if self.flicker_corner_hz > 0:
            b = 1.0 - self.alpha
            if lo == 0 and b <= 0:
                raise ValueError(f"f_lo_hz must be > 0 where the flicker part "
                                 f"(alpha={self.alpha!r}) diverges at 0; got 0.0")
            if b == 0:
                shape = np.log(hi / lo)
            elif lo == 0:
                shape = hi**b / b
            else:  # lo^b (exp(b ln(hi/lo)) - 1)/b, accurate for alpha near 1
                shape = lo**b * np.expm1(b * np.log(hi / lo)) / b
            flicker = self.flicker_corner_hz**self.alpha * shape
        return float(np.sqrt(self.white_psd * ((hi - lo) + flicker)))

    def sample(self, n_samples: int, seed: int, *, f_min_hz: float | None = None
               ) -> NDArray[np.float64]:
        """Draw the noise at this spectrum's sample time (:func:`noise_from_psd`).

        Parameters
        ----------
        n_samples : int
            Length of the sequence, >= 2.
        seed : int
            Seed of ``numpy.random.default_rng``, an integer >= 0.
        f_min_hz : float, optional
            Below this frequency [Hz] the PSD is held at its value there (default: no hold).

        Returns
        -------
        ndarray
            ``n_samples`` samples at ``dt`` [units].

        Raises
        ------
        ValueError
            As :func:`noise_from_psd`.
        """
        return noise_from_psd(self, n_samples, self.dt, seed=seed, f_min_hz=f_min_hz)
