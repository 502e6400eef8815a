"""Rate-independent actuator hysteresis: the Prandtl-Ishlinskii operator.

A Prandtl-Ishlinskii (PI) operator maps an input ``u`` to an output
``y = gain (linear_weight u + sum_i weights[i] p_i)``, a weighted sum of the input and of
play operators (backlash elements) ``p_i``, each with its threshold ``r_i >= 0``: per sample
``p_i <- min(max(p_i, u - r_i), u + r_i)``. It is the actuator model of a piezo stage's
input: ``u`` the commanded input, ``y`` what the plant receives, both in the plant input's
units (e.g. V); the thresholds are in those units, the weights and the gain are
dimensionless.

Why this model (rather than Bouc-Wen or a Preisach density):

- it is rate-independent by construction: the output depends on the input's values and
  their order, not on their timing (triangles at 1 Hz and at 300 Hz with the same extremes
  trace the same loop);
- its minor loops close and are congruent, and a reversal is forgotten once the input
  passes the reversal before it (wiping out): Masing's rule [BrokateSprekels1996]_, every
  branch after a reversal at ``(u_R, y_R)`` is ``y = y_R +- 2 phi(|u - u_R|/2)`` with ``phi``
  the virgin (initial loading) curve;
- hence a closed-form major loop, width ratio and describing function to test against,
  and the amplitude dependence set explicitly by the threshold density (uniform thresholds
  give Rayleigh-type loops, width growing as the amplitude squared);
- it is exactly invertible where its branches are strictly increasing (with ``gain > 0``:
  ``linear_weight > 0`` and every partial sum ``linear_weight + weights[0] + ... +
  weights[i] > 0``, the slopes of the virgin curve): the inverse is a PI operator too
  [Krejci2001]_, so a compensator can be built from it (not done here);
- it is a per-sample update with no differential equation to discretise: a compiled
  simulation kernel evaluates it as the reference :meth:`PrandtlIshlinskii.apply` does.

Written by hand: no well-kept Python library has it. Checked: scipy (nothing on
hysteresis); python-control 0.10 (``friction_backlash_nonlinearity`` is a single play, a
stateful scalar call with its sine describing function, not a weighted sum of plays);
numpy; PyPI's package index (no package named or described as a Prandtl-Ishlinskii
operator; ``hysteresis`` is post-processing of measured force-deformation curves for
OpenSeesPy, ``hysteron`` an event-based simulation of two-state hysterons); and GitHub
(Preisach notebooks and small unmaintained repositories only).

References
----------
.. [Krejci2001] P. Krejci and K. Kuhnen, "Inverse control of systems with hysteresis and
   creep", IEE Proc. Control Theory Appl. 148(3), 185-192 (2001).
.. [BrokateSprekels1996] M. Brokate and J. Sprekels, *Hysteresis and Phase Transitions*,
   Springer (1996), Ch. 2 (play operators, Masing's rule, wiping out).
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import count, describe, finite_scalar, positive_scalar

__all__ = ["MajorLoop", "PrandtlIshlinskii"]

#: Samples per block of :meth:`PrandtlIshlinskii.apply` (bounds its memory to
#: ``_BLOCK x n_plays`` floats for any input length).
_BLOCK = 8192

_WAVEFORMS = ("triangle", "sine")


def _real_array(value: ArrayLike, name: str, unit: str, one_d: bool = True
                ) -> NDArray[np.float64]:
    """``value`` as a finite float array (1-D, possibly empty, if ``one_d``), or raise
    naming ``name``."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{name} must be real numbers [{unit}]; got {describe(value)}")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be real numbers [{unit}]; got {describe(value)}") from exc
    if one_d and arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D; got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if np.any(bad):
        i = tuple(int(j) for j in np.argwhere(bad)[0])
        where = f"{name}[{i[0]}]" if one_d else f"{name}[{i}]" if i else name
        raise ValueError(f"{name} must be finite [{unit}]; got {where} = {float(arr[i])!r} "
                         f"({int(bad.sum())} bad value(s) of {arr.size})")
    return arr


def _waveform(waveform: object) -> str:
    if waveform not in _WAVEFORMS:
        raise ValueError(f"waveform must be one of {_WAVEFORMS}; got {describe(waveform)}")
    return str(waveform)


@dataclass(frozen=True)
class MajorLoop:
    """The two branches of an operator's symmetric periodic loop at one input amplitude.

    Returned by :meth:`PrandtlIshlinskii.major_loop`. The arrays are read-only.

    Attributes
    ----------
    amplitude : float
        Input amplitude ``U`` of the loop [input units], > 0: the input swings over
        ``[-U, U]``.
    u : ndarray
        The inputs where the branches are evaluated [input units], in ``[-U, U]``.
    ascending : ndarray
        The ascending branch (input rising from ``-U``) at ``u`` [output units].
    descending : ndarray
        The descending branch (input falling from ``U``) at ``u`` [output units].
    """

    amplitude: float
    u: NDArray[np.float64]
    ascending: NDArray[np.float64]
    descending: NDArray[np.float64]


@dataclass(frozen=True)
class PrandtlIshlinskii:
    """A Prandtl-Ishlinskii hysteresis operator: a linear term plus weighted play operators.

    The output is ``y = gain (linear_weight u + sum_i weights[i] p_i)`` with each play
    updated per sample as ``p_i <- min(max(p_i, u - r_i), u + r_i)`` (``r_i`` =
    ``thresholds[i]``), the plays starting at 0 (the virgin state, for an input that
    starts at 0). The sum is taken in index order, starting from the linear term:
    ``acc = linear_weight * u; acc += weights[0] * p_0; acc += weights[1] * p_1; ...;
    y = gain * acc`` (no fused multiply-add): the reference :meth:`apply` and the compiled
    simulation kernel use exactly this order, so they agree to the last bit.

    Parameters
    ----------
    thresholds : array_like, 1-D
        Play thresholds ``r_i`` [input units], finite, >= 0 and strictly increasing; may be
        empty (no plays: the linear gain ``gain * linear_weight``).
    weights : array_like, 1-D
        Play weights [-], finite, one per threshold (any sign; the branches increase where
        ``linear_weight + weights[0] + ... + weights[i] > 0`` for every ``i``).
    linear_weight : float
        Weight of the linear term [-], finite (keyword-only).
    gain : float
        Overall gain [-], finite and non-zero (keyword-only).

    Raises
    ------
    TypeError
        If an argument is not numeric.
    ValueError
        If an array is not 1-D or not finite, the thresholds are negative or not strictly
        increasing, the lengths differ, or ``gain`` is 0.

    See Also
    --------
    PrandtlIshlinskii.uniform : a uniform threshold density with a given loop width.

    Notes
    -----
    Attributes: ``thresholds`` and ``weights`` (read-only contiguous float64 arrays),
    ``linear_weight`` and ``gain`` (floats), :attr:`n_plays`. The analytic results
    (:meth:`virgin`, :meth:`major_loop`, :meth:`width_ratio`, :meth:`first_harmonic`)
    follow from Masing's rule [BrokateSprekels1996]; the operator is linear in its plays,
    so they hold for weights of any sign.

    Examples
    --------
    Two plays, one with threshold 0 (a pure follower) and one of threshold 0.5, driven
    0 -> 1 -> 0 -> -1 -> 0: the output at 0 depends on the way there.

    >>> from resetlab.hysteresis import PrandtlIshlinskii
    >>> op = PrandtlIshlinskii([0.0, 0.5], [0.5, 0.25])
    >>> op.apply([0.0, 1.0, 0.0, -1.0, 0.0]).tolist()
    [0.0, 1.625, 0.125, -1.625, -0.125]
    >>> op.n_plays, PrandtlIshlinskii([], [], gain=2.0).apply([0.5]).tolist()
    (2, [1.0])
    """

    thresholds: NDArray[np.float64]
    weights: NDArray[np.float64]
    _: KW_ONLY
    linear_weight: float = 1.0
    gain: float = 1.0
    _n: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        r = _real_array(self.thresholds, "thresholds", "input units")
        w = _real_array(self.weights, "weights", "-")
        if r.size and r[0] < 0:
            raise ValueError(f"thresholds must be >= 0 [input units]; got thresholds[0] = "
                             f"{float(r[0])!r}")
        steps = np.flatnonzero(np.diff(r) <= 0)
        if steps.size:
            i = int(steps[0]) + 1
            raise ValueError(f"thresholds must be strictly increasing; got thresholds[{i}] = "
                             f"{float(r[i])!r} after thresholds[{i - 1}] = {float(r[i - 1])!r}")
        if w.size != r.size:
            raise ValueError(f"weights must have one value per threshold ({r.size}); got "
                             f"{w.size}")
        lw = finite_scalar(self.linear_weight, "linear_weight")
        g = finite_scalar(self.gain, "gain")
        if g == 0:
            raise ValueError("gain must be non-zero; got 0.0")
        for name, arr in (("thresholds", r), ("weights", w)):
            arr = np.ascontiguousarray(arr, dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "linear_weight", lw)
        object.__setattr__(self, "gain", g)
        object.__setattr__(self, "_n", int(r.size))

    @property
    def n_plays(self) -> int:
        """Number of play operators (0: a linear gain)."""
        return self._n

    def _state(self, initial: ArrayLike | None) -> NDArray[np.float64]:
        if initial is None:
            return np.zeros(self._n)
        p = _real_array(initial, "initial", "input units")
        if p.size != self._n:
            raise ValueError(f"initial must hold one play state per play, shape "
                             f"({self._n},); got shape {p.shape}")
        return p.copy()

    def apply(self, u: ArrayLike, initial: ArrayLike | None = None, *,
              return_state: bool = False
              ) -> NDArray[np.float64] | tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Run the operator on an input sequence (the reference implementation).

        Per sample ``k``, every play is clamped, ``p_i <- min(max(p_i, u_k - r_i),
        u_k + r_i)``, then ``y_k = gain (linear_weight u_k + sum_i weights[i] p_i)``,
        summed in index order (the class's Notes). Only the order of the values matters,
        not the sample times: the operator is rate-independent.

        Parameters
        ----------
        u : array_like, 1-D
            Input samples [input units], finite, at least one.
        initial : array_like, 1-D, optional
            Play states before the first sample [input units], one per play, finite
            (default: all 0, the virgin state).
        return_state : bool
            Also return the play states after the last sample, to continue the run later
            (as ``scipy.signal.lfilter`` returns its final state with ``zi``).

        Returns
        -------
        y : ndarray
            Output samples [output units], the shape of ``u``.
        state : ndarray
            Only with ``return_state``: the play states after the last sample
            [input units], shape ``(n_plays,)``.

        Raises
        ------
        TypeError
            If ``u`` or ``initial`` is not numeric.
        ValueError
            If ``u`` is not 1-D, empty or not finite, or ``initial`` does not hold one
            finite value per play.

        Examples
        --------
        A run split in two, the state carried over, equals the run in one piece:

        >>> import numpy as np
        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> op = PrandtlIshlinskii.uniform(1.0, 0.05, 8)
        >>> u = np.sin(np.linspace(0.0, 20.0, 400))
        >>> y1, state = op.apply(u[:150], return_state=True)
        >>> bool(np.array_equal(np.r_[y1, op.apply(u[150:], state)], op.apply(u)))
        True
        """
        x = _real_array(u, "u", "input units")
        if x.size == 0:
            raise ValueError("u must hold at least one sample; got an empty array")
        p = self._state(initial)
        y = np.empty_like(x)
        r, w = self.thresholds, self.weights
        for start in range(0, x.size, _BLOCK):
            blk = x[start:start + _BLOCK]
            acc = self.linear_weight * blk
            if self._n:
                lo = blk[:, None] - r
                hi = blk[:, None] + r
                plays = np.empty_like(lo)
                for k in range(blk.size):
                    np.maximum(p, lo[k], out=p)
                    np.minimum(p, hi[k], out=p)
                    plays[k] = p
                for i in range(self._n):  # index order, as the kernel sums
                    acc += w[i] * plays[:, i]
            y[start:start + blk.size] = self.gain * acc
        return (y, p) if return_state else y

    def virgin(self, x: ArrayLike) -> NDArray[np.float64]:
        """The virgin (initial loading) curve ``phi(x)``, the output on a rising input from 0.

        ``phi(x) = gain (linear_weight x + sum_i weights[i] max(x - r_i, 0))``, summed in
        index order: bit for bit the output of :meth:`apply` on a non-decreasing input
        that starts at 0 from the virgin state.

        Parameters
        ----------
        x : array_like
            Inputs [input units], finite and >= 0, any shape.

        Returns
        -------
        ndarray
            ``phi(x)`` [output units], the shape of ``x``.

        Raises
        ------
        TypeError
            If ``x`` is not numeric.
        ValueError
            If ``x`` is not finite or has a value < 0.

        Examples
        --------
        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> PrandtlIshlinskii([0.0, 0.5], [0.5, 0.25]).virgin([0.0, 0.5, 1.0]).tolist()
        [0.0, 0.75, 1.625]
        """
        xs = _real_array(x, "x", "input units", one_d=False)
        if np.any(xs < 0):
            raise ValueError(f"x must be >= 0 (the virgin curve starts at 0) [input units]; "
                             f"got {float(xs[xs < 0].flat[0])!r}")
        return self._phi(xs)

    def _phi(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        acc = self.linear_weight * x
        for i in range(self._n):
            acc = acc + self.weights[i] * np.maximum(x - self.thresholds[i], 0.0)
        return self.gain * acc

    def major_loop(self, amplitude: float, u: ArrayLike) -> MajorLoop:
        """The analytic branches of the symmetric periodic loop of input amplitude ``U``.

        By Masing's rule, after the reversal at ``(U, phi(U))`` the descending branch is
        ``y = phi(U) - 2 phi((U - u)/2)`` and after the one at ``(-U, -phi(U))`` the
        ascending branch is ``y = -phi(U) + 2 phi((u + U)/2)``, ``phi`` the virgin curve
        (:meth:`virgin`). This is the loop an input swinging between ``-U`` and ``U``
        traces from its first reversal on, from the virgin state (plays with ``r_i >= U``
        never move; from another state they add a constant).

        Parameters
        ----------
        amplitude : float
            Input amplitude ``U`` [input units], > 0.
        u : array_like, 1-D
            Inputs where the branches are evaluated [input units], in ``[-U, U]``.

        Returns
        -------
        MajorLoop
            ``u`` and the ascending and descending branches there.

        Raises
        ------
        TypeError
            If an argument is not numeric.
        ValueError
            If ``amplitude`` is not > 0 or ``u`` is not 1-D, finite and within
            ``[-U, U]``.

        Examples
        --------
        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> loop = PrandtlIshlinskii([0.0, 0.5], [0.5, 0.25]).major_loop(1.0, [-1.0, 0.0, 1.0])
        >>> loop.ascending.tolist(), loop.descending.tolist()
        ([-1.625, -0.125, 1.625], [-1.625, 0.125, 1.625])
        """
        a = positive_scalar(amplitude, "amplitude", unit="input units")
        x = _real_array(u, "u", "input units")
        outside = np.abs(x) > a
        if np.any(outside):
            raise ValueError(f"u must lie in [-amplitude, amplitude] = [{-a!r}, {a!r}]; got "
                             f"{float(x[outside][0])!r}")
        top = self._phi(np.array(a))
        # Masing's rule; the clip keeps rounding of (U -+ u)/2 from going below 0
        up = -top + 2.0 * self._phi(np.clip((x + a) / 2.0, 0.0, a))
        down = top - 2.0 * self._phi(np.clip((a - x) / 2.0, 0.0, a))
        for arr in (x, up, down):
            arr.setflags(write=False)
        return MajorLoop(a, x, up, down)

    def width_ratio(self, amplitude: float) -> float:
        """The loop's width ratio ``h`` at amplitude ``U``: largest branch gap over peak-to-peak.

        Exact: both branches of :meth:`major_loop` are piecewise linear in ``u`` with
        their kinks at ``u = +-(U - 2 r_i)``, so the largest gap and the output's extremes
        are taken over those points and ``+-U``. With weights >= 0 the gap is largest at
        ``u = 0`` and ``h = (phi(U) - 2 phi(U/2))/phi(U)``.

        Parameters
        ----------
        amplitude : float
            Input amplitude ``U`` [input units], > 0.

        Returns
        -------
        float
            ``max |descending - ascending| / (max y - min y)`` over the loop [-].

        Raises
        ------
        TypeError
            If ``amplitude`` is not a real number.
        ValueError
            If ``amplitude`` is not > 0, or the loop's output does not move (peak-to-peak
            0: no ratio).

        Examples
        --------
        Uniform thresholds give Rayleigh-type loops: the ratio grows with the amplitude.

        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> op = PrandtlIshlinskii.uniform(1.0, 0.02)
        >>> round(op.width_ratio(1.0), 12), round(op.width_ratio(0.5), 5)
        (0.02, 0.0102)
        """
        a = positive_scalar(amplitude, "amplitude", unit="input units")
        r = self.thresholds[self.thresholds < a]
        pts = np.clip(np.unique(np.concatenate(([-a, 0.0, a], a - 2.0 * r, 2.0 * r - a))),
                      -a, a)
        loop = self.major_loop(a, pts)
        both = np.concatenate((loop.ascending, loop.descending))
        ptp = float(np.max(both) - np.min(both))
        if ptp == 0:
            raise ValueError(f"the loop at amplitude {a!r} has no output swing (peak-to-peak "
                             f"0): no width ratio")
        return float(np.max(np.abs(loop.descending - loop.ascending))) / ptp

    def first_harmonic(self, amplitude: float, waveform: str = "triangle") -> complex:
        """The describing function: the output's first harmonic over the input's, in steady state.

        For a symmetric periodic input of amplitude ``U`` (``"triangle"``, or ``"sine"``),
        ``N = gain (linear_weight + sum_{r_i < U} weights[i] N_i)`` with each play's
        describing function ``N_i``: for a triangle the play's output is the triangle
        delayed by ``beta_i = pi r_i/(2 U)`` (of the period's 2 pi) and clipped at
        ``+-(U - r_i)``, which gives ``N_i = cos(beta_i) exp(-j beta_i)``; for a sine,
        the backlash formula ``N_i = (1 + f(1 - 2 r_i/U))/2 - j (4 r_i/(pi U))(1 - r_i/U)``,
        ``f(x) = (2/pi)(arcsin x + x sqrt(1 - x^2))``. Plays with ``r_i >= U`` hold still
        and add nothing. Analytic, exact to rounding (the tests check it against the
        operator's own output on a sampled period).

        Parameters
        ----------
        amplitude : float
            Input amplitude ``U`` [input units], > 0.
        waveform : {"triangle", "sine"}
            The input's shape.

        Returns
        -------
        complex
            ``N``, with ``y_1 = N u_1`` for the first harmonics [-]; its real part is the
            in-phase gain (:meth:`inphase_gain`), ``-angle(N)`` the phase lag [rad],
            the same at every frequency (rate independence).

        Raises
        ------
        TypeError
            If ``amplitude`` is not a real number.
        ValueError
            If ``amplitude`` is not > 0 or ``waveform`` is not one of the two.

        Examples
        --------
        A 2.74 % loop normalised at 1 (in-phase gain 1) lags by 2.0 deg for a triangle
        and 1.33 deg for a sine of that amplitude:

        >>> import numpy as np
        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> from resetlab.units import rad_to_deg
        >>> op = PrandtlIshlinskii.uniform(1.0, 0.0274)
        >>> [round(float(rad_to_deg(-np.angle(op.first_harmonic(1.0, w)))), 2)
        ...  for w in ("triangle", "sine")]
        [2.0, 1.33]
        """
        a = positive_scalar(amplitude, "amplitude", unit="input units")
        shape = _waveform(waveform)
        moving = self.thresholds < a
        r, w = self.thresholds[moving], self.weights[moving]
        if shape == "triangle":
            beta = np.pi * r / (2.0 * a)
            n_i = np.cos(beta) * np.exp(-1j * beta)
        else:
            x = 1.0 - 2.0 * r / a
            f = (2.0 / np.pi) * (np.arcsin(x) + x * np.sqrt(1.0 - x * x))
            n_i = (1.0 + f) / 2.0 - 1j * (4.0 * r / (np.pi * a)) * (1.0 - r / a)
        return complex(self.gain * (self.linear_weight + np.sum(w * n_i)))

    def inphase_gain(self, amplitude: float, waveform: str = "triangle") -> float:
        """The in-phase first-harmonic gain ``Re N`` at input amplitude ``U``.

        The real part of :meth:`first_harmonic` (analytic, exact to rounding).

        Parameters
        ----------
        amplitude : float
            Input amplitude ``U`` [input units], > 0.
        waveform : {"triangle", "sine"}
            The input's shape.

        Returns
        -------
        float
            ``Re N`` [-].

        Raises
        ------
        TypeError
            If ``amplitude`` is not a real number.
        ValueError
            If ``amplitude`` is not > 0 or ``waveform`` is not one of the two.

        Examples
        --------
        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> round(PrandtlIshlinskii.uniform(0.2, 0.05).inphase_gain(0.2), 12)
        1.0
        """
        return self.first_harmonic(amplitude, waveform).real

    @classmethod
    def uniform(cls, amplitude: float, width_ratio: float, n_plays: int = 64, *,
                normalise: bool = True) -> PrandtlIshlinskii:
        """An operator with uniform thresholds on ``[0, U)`` and a given loop width at ``U``.

        Thresholds ``r_i = (i + 1/2) U/n``, equal weights ``c/n``, ``linear_weight = 1``;
        the symmetric loop of input amplitude ``U`` has a largest branch gap
        ``c W`` and a peak-to-peak ``2 U + c R``, ``W = (2/n) sum_i min(r_i, U - r_i)``,
        ``R = (2/n) sum_i (U - r_i)``, so ``c = 2 U h/(W - h R)``: feasible for
        ``h < W/R``, which is 1/2 for an even ``n`` (``1/2 + 1/(2 n^2)`` for an odd one),
        the limit of infinite play weights.

        Parameters
        ----------
        amplitude : float
            Input amplitude ``U`` at which the loop has the given width [input units], > 0.
        width_ratio : float
            ``h`` = largest branch gap over the output's peak-to-peak at ``U`` [-], in
            ``[0, W/R)`` (0: the linear gain).
        n_plays : int
            Number of plays ``n``, >= 1.
        normalise : bool
            Set ``gain`` so that the in-phase first-harmonic gain of a triangle of
            amplitude ``U`` is exactly 1 (else ``gain = 1``).

        Returns
        -------
        PrandtlIshlinskii

        Raises
        ------
        TypeError
            If ``amplitude`` or ``width_ratio`` is not a real number.
        ValueError
            If ``amplitude`` is not > 0, ``n_plays`` is not an integer >= 1, or
            ``width_ratio`` is outside ``[0, W/R)`` (the message names the limit).

        Notes
        -----
        Why normalise: a model of the stage is calibrated with the linear plant alone, so
        an actuator added to it must keep the gain the calibration saw at the operating
        amplitude, or it changes the loop twice over. It matters most for a damping loop
        tuned to ``1/G(0)``, as the NRC loop of the paper the suite reproduces
        (``k = 1/|G(0)|``): its inner return difference at DC is ``1 - kappa`` for an
        actuator gain ``kappa``, so the damped plant's pole sits at the origin (the
        integrator the tuning assumed) only for ``kappa = 1``; above 1 it moves into the
        right half-plane, below 1 into the left (a low-frequency lag instead). The
        uniform thresholds are symmetric about ``U/2``, so the normalisation is also the
        one of a sine, and of the projection on the triangle itself: all three give
        ``gain = 1/(1 + sum_i weights[i]/2)``.

        Examples
        --------
        >>> from resetlab.hysteresis import PrandtlIshlinskii
        >>> op = PrandtlIshlinskii.uniform(1.0, 0.05)
        >>> op.n_plays, round(op.width_ratio(1.0), 12), round(op.inphase_gain(1.0), 12)
        (64, 0.05, 1.0)
        >>> round(op.gain, 6), round(op.inphase_gain(1.0, "sine"), 12)
        (0.9, 1.0)
        """
        a = positive_scalar(amplitude, "amplitude", unit="input units")
        h = finite_scalar(width_ratio, "width_ratio")
        n = count(n_plays, "n_plays")
        r = (np.arange(n) + 0.5) / n * a
        wid = 2.0 * np.sum(np.minimum(r, a - r)) / n
        rise = 2.0 * np.sum(a - r) / n
        limit = float(wid / rise)
        if not 0.0 <= h < limit:
            raise ValueError(f"width_ratio must be in [0, {limit:.6g}) for {n} uniform plays "
                             f"({limit:.6g}: the limit of infinite play weights); got {h!r}")
        c = 2.0 * a * h / (wid - h * rise)
        op = cls(r, np.full(n, c / n))
        if not normalise:
            return op
        return cls(r, op.weights, gain=1.0 / op.inphase_gain(a))
