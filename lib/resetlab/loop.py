"""Reset control loops in the frequency domain: the general structure and the paper's.

:class:`ResetLoop` is the general zero-crossing structure of van Eijk, Kostic and
HosseinNia (2025): the error ``e = r - y`` passes a pre-filter ``C_pre``; its
output ``e_r`` drives the reset element ``R`` (trigger ``C_s e_r``) and a
parallel linear path ``C_par``; their sum passes a post-filter ``C_pos`` into the
plant ``G``, optionally closed by an inner damping loop (``u = u_t - C_d y``).
:class:`DualLoop` is the paper's Fig. 2 as its special case (``C_pre = 1``, no
``C_par``, ``C_pos = C_t``): one implementation, two constructors.

The analysis is the describing-function one (paper Eq. 8-12, HOSIDFs of the reset
element with its shaping filter), the pseudo-sensitivity [vanEijk2025] with a
prediction of the resets per period and the reliability metrics ``sigma_t``,
``sigma_d`` [Hosseini2026r], and the frequency-domain stability test ``theta_N``
[Hosseini2026s] (:mod:`resetlab.stability`). Every block may be measured
frequency-response data; where the data do not cover a harmonic ``n omega``, the
pseudo-sensitivity uses the harmonics that are covered and says how many.
"""

from __future__ import annotations

import threading
import warnings
from collections import OrderedDict
from dataclasses import dataclass
from functools import cached_property

import control as ct
import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._crossings import periodic_crossings
from ._fingerprint import fingerprint
from ._validate import (
    as_frequencies,
    count,
    describe,
    finite_scalar,
    harmonic_order,
    positive_scalar,
    siso_lti,
)
from .cglp import CgLp
from .hosidf import hosidf, hosidf_at_phase, trigger_phase
from .lti import evaluate
from .margins import LoopMargins, bandwidth, loop_margins
from .reliability import TriggerReliability, trigger_reliability
from .reset import ResetElement
from .stability import ResetStability, reset_stability, theta_n

__all__ = ["DualLoop", "PseudoSensitivity", "ResetLoop", "UnstableLoopError"]


class UnstableLoopError(ValueError):
    """The base-linear closed loop has poles in the closed right half-plane.

    A ``ValueError``: raised by :class:`ResetLoop` (and :meth:`ResetLoop.check_stable`)
    when the loop with ``R_bl`` in place of the reset element is unstable.
    """


@dataclass(frozen=True)
class PseudoSensitivity:
    """Pseudo-sensitivity of the reset loop [vanEijk2025] and its trigger metrics.

    Returned by :meth:`ResetLoop.pseudo_sensitivity`.

    Attributes
    ----------
    omega : ndarray
        Reference frequencies [rad/s].
    harmonics : ndarray of int
        Harmonic orders ``1, 3, 5, ...`` of the rows of ``S``.
    S : ndarray, complex, (harmonics, omega)
        Harmonics of the error ``e`` for a unit sinusoidal reference (``S[0]`` is
        ``S_er,1``); zero where a harmonic was not used (see ``harmonics_used``).
    magnitude : ndarray
        Peak of ``|e(t)|`` over a period, per unit reference amplitude.
    resets_per_period : ndarray of int
        Predicted zero crossings of the trigger per period (2 where the HOSIDF
        assumption holds).
    sigma2 : ndarray
        ``(sqrt(sum_n |S_n|^2) - |S_1|)/|S_1|``, relative harmonic content [-]
        (the toolbox reports it in percent).
    trigger : ndarray, complex, (harmonics, omega)
        Harmonics of the reset trigger ``q = C_s e_r`` (``e_r = C_pre e``).
    harmonics_used : ndarray of int
        Number of harmonic orders used at each frequency: all of ``harmonics``
        for models; fewer where measured data do not cover ``n omega`` (the
        uncovered ones are left out, never extrapolated).
    samples_per_period : int
        Samples of the period on which the signals are rebuilt.

    Notes
    -----
    ``sigma_t`` and ``sigma_d`` (:mod:`resetlab.reliability`) are computed on first
    access, from ``trigger``.
    """

    omega: NDArray[np.float64]
    harmonics: NDArray[np.int_]
    S: NDArray[np.complex128]
    magnitude: NDArray[np.float64]
    resets_per_period: NDArray[np.int_]
    sigma2: NDArray[np.float64]
    trigger: NDArray[np.complex128]
    harmonics_used: NDArray[np.int_]
    samples_per_period: int = 1024

    @cached_property
    def reliability(self) -> TriggerReliability:
        """``sigma_t``, ``sigma_d`` and where they are defined (:func:`trigger_reliability`)."""
        return trigger_reliability(self.trigger, self.harmonics, self.samples_per_period)

    @property
    def sigma_t(self) -> NDArray[np.float64]:
        """Reset-instant time deviation ``sigma_t`` [fraction of half a period] [Hosseini2026r]."""
        return self.reliability.sigma_t

    @property
    def sigma_d(self) -> NDArray[np.float64]:
        """Reset-trigger value reliability ``sigma_d`` [-] [Hosseini2026r]; NaN where undefined."""
        return self.reliability.sigma_d


#: Grids whose block responses a ResetLoop remembers (smaller ones cost less to recompute
#: than to look up; larger ones would hold too much memory), and how many it keeps.
_MEMO_SIZES = (64, 200_000)
_MEMO_ENTRIES = 8
_MEMO_LOCK = threading.Lock()

# compiled on first use (and cached on disk): importing the library compiles nothing
@numba.njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _period_stats(ce, cq, basis, peak, count):  # pragma: no cover - compiled
    """Per row ``i``: ``peak[i] = max_k |ce[i] @ basis[:, k]|`` and ``count[i]`` the periodic
    sign changes of ``cq[i] @ basis`` (exact zeros carry the last non-zero sign, around the
    period: a zero at the first sample takes the sign of the period's last non-zero one)."""
    m, h2 = ce.shape
    n = basis.shape[1]
    e = np.empty(n)
    q = np.empty(n)
    for i in range(m):
        for k in range(n):
            e[k] = 0.0
            q[k] = 0.0
        for j in range(h2):
            a = ce[i, j]
            b = cq[i, j]
            for k in range(n):
                e[k] += a * basis[j, k]
                q[k] += b * basis[j, k]
        big = 0.0
        for k in range(n):
            big = max(big, abs(e[k]))
        peak[i] = big
        count[i] = periodic_crossings(q)


def _over_period(c_e: NDArray, c_q: NDArray, orders: NDArray, samples: int
                 ) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """Peak of ``|e|`` and periodic sign changes of ``q`` over one sampled period.

    ``e(theta) = sum_n |c_n| sin(n theta + angle c_n)`` (and ``q`` from ``c_q``) at
    ``theta_k = 2 pi k/samples``, per column of the harmonics ``(orders, frequencies)``,
    evaluated as ``Re c_n sin(n theta) + Im c_n cos(n theta)`` on a sine/cosine basis
    built once (compiled, one frequency at a time: no sine per harmonic, frequency and
    sample, no large arrays). The crossings are counted as
    :func:`resetlab.signals.count_sign_changes` with ``periodic=True`` counts them, except
    that exact zeros at the start of the period carry the sign from its end (the signal is
    periodic), so a crossing exactly at ``theta = 0`` counts once.
    """
    phase = 2 * np.pi * np.arange(samples) / samples
    arg = orders[:, None] * phase[None, :]
    basis = np.ascontiguousarray(np.vstack([np.sin(arg), np.cos(arg)]))
    ce = np.ascontiguousarray(np.hstack([c_e.real.T, c_e.imag.T]), dtype=float)
    cq = np.ascontiguousarray(np.hstack([c_q.real.T, c_q.imag.T]), dtype=float)
    peak = np.empty(ce.shape[0])
    count = np.empty(ce.shape[0], dtype=np.int64)
    _period_stats(ce, cq, basis, peak, count)
    return peak, count.astype(int)


def _block(value: object, name: str) -> ct.LTI | None:
    """A controller block: None (absent), a real number (a static gain), or a SISO
    continuous-time python-control system (``FrequencyResponseData`` of measured data included)."""
    if value is None or isinstance(value, ct.LTI):
        return siso_lti(value, name, allow_none=True)
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return ct.tf([finite_scalar(value, name)], [1.0])
    raise TypeError(f"{name} must be a python-control SISO system (tf, ss, frd), a real "
                    f"number or None; got {describe(value)}")


def _identically_zero(block: ct.LTI | None) -> bool:
    """True if ``block`` is the zero system: a zero numerator, a state space whose ``D`` and
    Markov parameters ``C A^k B`` are all exactly 0 (``C = 0`` or ``B = 0`` among them), or
    measured data that are 0 at every frequency."""
    if block is None:
        return False
    if isinstance(block, ct.FrequencyResponseData):
        return bool(np.all(np.asarray(block.frdata) == 0))
    if isinstance(block, ct.TransferFunction):
        return bool(np.all(np.asarray(block.num[0][0]) == 0))
    ss = ct.ss(block)
    if np.any(ss.D != 0):
        return False
    v = ss.B
    for _ in range(ss.nstates):
        if np.any(ss.C @ v != 0):
            return False
        v = ss.A @ v
    return True


#: Why a zero block is refused: it makes every reset impossible, silently.
_ZERO_BLOCKS = {
    "shaping": "shaping is identically zero (C_s = 0): the reset trigger C_s e_r is then 0 at "
               "all times and the reset element never resets; give shaping=None for the "
               "trigger e_r itself",
    "c_pre": "c_pre is identically zero (C_pre = 0): the reset element's input e_r = C_pre e "
             "and its trigger are then 0 at all times, so it never resets (and nothing of "
             "the error reaches the controller); give c_pre=None for C_pre = 1",
}


class _Block:
    """A controller block attribute of a loop: whatever is assigned goes through
    :func:`_block` (a number becomes a static-gain transfer function; anything else that
    is not a SISO continuous-time system or None is refused, naming the block). An
    identically zero ``shaping``, or ``c_pre`` of a loop with a reset element, is refused:
    the trigger would be 0 at all times (:data:`_ZERO_BLOCKS`)."""

    def __set_name__(self, owner, name: str) -> None:
        self.name, self.key = name, f"_{name}"

    def __get__(self, obj, owner=None):
        return self if obj is None else obj.__dict__.get(self.key)

    def __set__(self, obj, value) -> None:
        block = _block(value, self.name)
        if self.name in _ZERO_BLOCKS and _identically_zero(block) and (
                self.name == "shaping" or getattr(obj, "reset", None) is not None):
            raise ValueError(_ZERO_BLOCKS[self.name])
        obj.__dict__[self.key] = block


def _frd_range(blocks) -> tuple[float, float]:
    """``(lowest, highest)`` frequency [rad/s] every measured-data block covers (0, inf if none)."""
    lo, hi = 0.0, np.inf
    for b in blocks:
        if isinstance(b, ct.FrequencyResponseData):
            grid = np.asarray(b.omega, dtype=float)
            lo, hi = max(lo, float(grid.min())), min(hi, float(grid.max()))
    return lo, hi


class ResetLoop:
    """A general zero-crossing reset control loop, analysed in the frequency domain.

    ``e = r - y``; ``e_r = C_pre e``; ``u_r = R(e_r)`` reset when ``C_s e_r`` crosses
    zero; ``v = u_r + C_par e_r``; ``u_t = C_pos v``; ``u = u_t - C_d y`` into the
    plant ``G`` (the damping loop is optional). This is the structure of van Eijk,
    Kostic and HosseinNia (2025) and of the TU Delft reset-control toolbox, with the
    paper's inner damping loop around the plant.

    Parameters
    ----------
    plant : control.LTI or plant object
        ``G(s)``: any python-control SISO LTI (``FrequencyResponseData`` of measured
        data included) or an object following the plant protocol of
        :mod:`resetlab.plant` (:class:`~resetlab.plant.ModalPlant`,
        :class:`~resetlab.plant.DelayedPlant`).
    reset : ResetElement, CgLp or None
        The reset element, its own feedthrough ``D_R`` included; a
        :class:`~resetlab.cglp.CgLp` is split into its reset element and its linear
        part ``k_c C_l``, which goes in series after the sum: ``C_pos`` becomes
        ``k_c C_l C_pos`` (so ``C_par`` runs beside the CgLp's reset element, before
        its lead-lag). None for a linear loop (``R = 1``).
    c_pre, c_par, c_pos : control.LTI, float or None
        Pre-filter (None: 1), parallel linear path beside the reset element (None:
        absent) and post-filter (None: 1). A number is a static gain.
    shaping : control.LTI or None
        Shaping filter ``C_s(s)`` in the reset-trigger path (needs ``reset``).
    damping : control.LTI or None
        Inner-loop damping controller ``C_d(s)``.
    check_stability : bool
        Raise :class:`UnstableLoopError` if the base-linear closed loop is unstable
        (needs realisations of every block; measured data are warned about).

    Raises
    ------
    TypeError
        If a block is not a python-control system, a number or None, ``plant`` is
        not a plant, or ``reset`` is neither a ResetElement nor a CgLp.
    ValueError
        If a block is not SISO continuous-time, ``shaping`` is given without ``reset``,
        or the reset trigger ``C_s C_pre e`` would be identically zero (a ``shaping`` of
        0, or a ``c_pre`` of 0 with a reset element: it would never reset; the message
        names the block, here and when such a block is assigned later).
    UnstableLoopError
        With ``check_stability``, if the base-linear closed loop is unstable.

    See Also
    --------
    DualLoop : the paper's dual loop, this class with ``C_pre = 1``, no ``C_par``.
    resetlab.sim.simulate : the loop as a sampled controller runs it.

    Notes
    -----
    Describing functions: ``L_1 = C_pre (H_1 + C_par) C_pos G_d`` and, for ``n > 1``,
    ``L_n = C_pre(j omega) H_n(omega) C_pos(jn omega) G_d(jn omega)``, with ``G_d``
    the damped plant and ``H_n`` the HOSIDFs of ``R`` with its shaping filter
    (paper Eq. 9 for ``C_pre = 1``, ``C_par = 0``).

    References
    ----------
    L. F. van Eijk, D. Kostic, S. H. HosseinNia, "Frequency Response Analysis of
    General Zero-Crossing Reset Control Systems", IEEE Control Systems Letters, 2025
    [vanEijk2025].

    Examples
    --------
    A PI and a 20 deg CgLp on a mass-spring-damper: against the PI alone the CgLp
    adds its 20 deg of phase margin at a nearly unchanged crossover [rad/s]:

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> pi = rl.pi_controller(0.3, 600.0)
    >>> w = np.geomspace(1.0, 1e5, 2000)
    >>> for lp in (rl.ResetLoop(G, None, c_pos=pi), rl.ResetLoop(G, cg, c_pos=pi)):
    ...     m = lp.margins(w)
    ...     print(round(m.omega_b, 1), round(float(np.rad2deg(m.phase_margin)), 1))
    196.9 105.8
    198.9 125.9
    """

    c_pre = _Block()
    c_par = _Block()
    c_pos = _Block()
    shaping = _Block()
    damping = _Block()

    def __init__(self, plant, reset=None, *, c_pre=None, c_par=None, c_pos=None,
                 shaping=None, damping=None, check_stability: bool = True) -> None:
        if not (isinstance(plant, ct.LTI) or callable(plant)):
            raise TypeError(f"plant must be a python-control LTI or a plant object; "
                            f"got {type(plant).__name__}")
        if isinstance(plant, ct.LTI):
            siso_lti(plant, "plant")
        c_pos = _block(c_pos, "c_pos")
        if isinstance(reset, CgLp):
            c_pos = reset.linear_part if c_pos is None else reset.linear_part * c_pos
            reset = reset.reset_element
        if reset is not None and not isinstance(reset, ResetElement):
            raise TypeError(f"reset must be a ResetElement, a CgLp or None; "
                            f"got {type(reset).__name__}")
        self.plant = plant
        self.reset = reset
        self.c_pre, self.c_par, self.c_pos = c_pre, c_par, c_pos
        self.shaping, self.damping = shaping, damping
        if self.shaping is not None and reset is None:
            raise ValueError("shaping needs a reset element: got shaping with reset=None")
        self._memo: OrderedDict = OrderedDict()
        if check_stability:
            self.check_stable()

    def __repr__(self) -> str:
        names = ("c_pre", "c_par", "c_pos", "shaping", "damping")
        given = [n for n in names if getattr(self, n) is not None]
        kind = "linear" if self.reset is None else f"{self.reset.n_states}-state reset element"
        return (f"{type(self).__name__}(plant={type(self.plant).__name__}, {kind}, "
                f"blocks: {', '.join(given) or 'none'})")

    def __getstate__(self) -> dict:
        """Pickled and copied without the remembered block responses."""
        return {k: v for k, v in self.__dict__.items() if k != "_memo"}

    @property
    def blocks(self) -> tuple:
        """Every block that a frequency response of the loop evaluates."""
        return (self.plant, self.damping, self.c_pre, self.c_par, self.c_pos, self.shaping)

    def frequency_range(self) -> tuple[float, float]:
        """``(lowest, highest)`` frequency [rad/s] the loop can be evaluated at.

        ``(0, inf)`` for models; the intersection of the measured ranges where some
        block is frequency-response data (a harmonic ``n omega`` must lie inside it).

        Returns
        -------
        tuple of float
        """
        return _frd_range(self.blocks)

    def _remembered(self, what: str, blocks: tuple, w: NDArray, compute):
        """``compute()``, remembered for the last few (blocks' contents, grid) pairs.

        The key holds the contents of the blocks involved (:func:`_fingerprint`) and of the
        grid, so reassigning or changing a block is never answered from memory; the arrays
        kept are read-only and never handed out (callers get products or copies). The memory
        is shared safely between threads (one loop in a threaded sweep): its updates hold a
        lock; the computation does not.
        """
        if not (_MEMO_SIZES[0] <= w.size <= _MEMO_SIZES[1]):
            return compute()
        prints = tuple(fingerprint(b) for b in blocks)
        if any(p is None for p in prints):
            return compute()
        memo = self.__dict__.setdefault("_memo", OrderedDict())
        # a cheap key for the grid (shape, ends, sum), then an exact comparison on a hit
        key = (what, prints, w.dtype.str, w.shape, float(w.flat[0]), float(w.flat[-1]),
               float(np.sum(w)))
        with _MEMO_LOCK:
            hit = memo.get(key)
            if hit is not None and np.array_equal(hit[0], w):
                memo.move_to_end(key)
                return hit[1]
        value = compute()
        value.setflags(write=False)
        grid = np.array(w)
        grid.setflags(write=False)
        with _MEMO_LOCK:
            memo[key] = (grid, value)
            while len(memo) > _MEMO_ENTRIES:
                memo.popitem(last=False)
        return value

    # -- linear blocks -------------------------------------------------------------------
    def damped_plant(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``G/(1 + G C_d)`` at ``omega`` [rad/s]: the plant seen by the outer loop.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.

        Returns
        -------
        ndarray of complex
            The shape of ``omega`` (``G`` itself without damping).

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0.
        """
        g = evaluate(self.plant, omega)
        if self.damping is None:
            return g
        return g / (1.0 + g * evaluate(self.damping, omega))

    def reset_bl(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Base-linear reset element ``R_bl(j omega)`` (1 for a linear loop).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.

        Returns
        -------
        ndarray of complex
            The shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0.
        """
        w = as_frequencies(omega)
        if self.reset is None:
            return np.ones(w.shape, dtype=complex)
        r = self.reset
        if r.n_states == 1:  # python-control's own one-state formula, without building it
            return (r.C_R[0, 0] / (1j * w - r.A_R[0, 0])) * r.B_R[0, 0] + r.D_R
        return evaluate(r.base_linear, w)

    def reset_hosidf(self, omega: ArrayLike, n: int = 1) -> NDArray[np.complex128]:
        """``H_n`` of the reset element with its shaping filter (1, 0, 0... if linear).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.
        n : int
            Harmonic order [-], >= 1.

        Returns
        -------
        ndarray of complex
            The shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0, or ``n`` is not
            an integer >= 1.
        """
        w = as_frequencies(omega)
        n = harmonic_order(n)
        if self.reset is None:
            return np.full(w.shape, 1.0 if n == 1 else 0.0, dtype=complex)
        return self._hosidf(w, n).copy()

    def _hosidf(self, w: NDArray, n: int) -> NDArray[np.complex128]:
        """``H_n`` with the shaping filter (remembered; not to be changed by the caller)."""
        def compute():
            flat = w.reshape(-1)
            phi = self._remembered("phase", (self.shaping,), flat,
                                   lambda: trigger_phase(self.shaping, flat))
            return hosidf_at_phase(self.reset, flat, phi, n).reshape(w.shape)

        return self._remembered(f"hosidf{n}", (self.reset, self.shaping), w, compute)

    def _response(self, block, w: NDArray, what: str) -> NDArray[np.complex128] | None:
        """``block(j w)``, remembered (None for an absent block; not to be changed)."""
        if block is None:
            return None
        return self._remembered(what, (block,), w, lambda: evaluate(block, w))

    def _linear_chain(self, omega: NDArray) -> NDArray[np.complex128]:
        """``C_pos(j omega) G/(1 + G C_d)``: everything after the sum of the reset element and
        ``C_par`` (remembered, not to be changed by the caller)."""
        w = np.asarray(omega)
        if self.c_pos is None:
            return self._remembered("chain", (self.plant, self.damping), w,
                                    lambda: self.damped_plant(w))
        return self._remembered("chain", (self.plant, self.damping, self.c_pos), w,
                                lambda: evaluate(self.c_pos, w) * self.damped_plant(w))

    def _reset_part(self, w: NDArray, n: int) -> NDArray[np.complex128]:
        """``H_n`` as :meth:`reset_hosidf` (1, 0, 0... if linear), without a copy."""
        if self.reset is None:
            return np.full(w.shape, 1.0 if n == 1 else 0.0, dtype=complex)
        return self._hosidf(w, n)

    def _with_par(self, h: NDArray, w: NDArray) -> NDArray[np.complex128]:
        """``C_pre (h + C_par)`` at ``w``: a first-harmonic gain of the reset part times the
        linear paths around it (``h`` itself for ``C_pre = 1`` and no ``C_par``)."""
        par = self._response(self.c_par, w, "c_par")
        pre = self._response(self.c_pre, w, "c_pre")
        if par is not None:
            h = h + par
        return h if pre is None else pre * h

    def base_linear_open_loop(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Base-linear open loop ``L_bl = C_pre (R_bl + C_par) C_pos G_d`` at ``omega``.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.

        Returns
        -------
        ndarray of complex
            The shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0.
        """
        w = as_frequencies(omega)
        return self._with_par(self.reset_bl(w), w) * self._linear_chain(w)

    # -- describing-function analysis, paper Eq. (9)-(11) ---------------------------------
    def open_loop(self, omega: ArrayLike, n: int = 1) -> NDArray[np.complex128]:
        """``L_n``: the n-th harmonic of ``y`` per unit first harmonic of ``e`` (Eq. 9).

        ``L_1 = C_pre (H_1 + C_par) C_pos G_d`` at ``omega``; for ``n > 1``,
        ``L_n = C_pre(j omega) H_n(omega) C_pos G_d |_{jn omega}``.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.
        n : int
            Harmonic order [-], >= 1 (even orders vanish).

        Returns
        -------
        ndarray of complex
            ``L_n``, the shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0, ``n`` is not an
            integer >= 1, or (measured data) ``n omega`` is outside the measured range.

        Notes
        -----
        Paper Eq. (9) for ``C_pre = 1`` and no ``C_par``.

        Examples
        --------
        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> wb = loop.margins(np.geomspace(1.0, 1e5, 2000)).omega_b
        >>> np.abs(loop.open_loop([wb], 1)).round(9).tolist()  # |L_1| = 1 at crossover
        [1.0]
        >>> np.abs(loop.open_loop([200.0], 3)).round(4).tolist()
        [0.1523]
        """
        w = as_frequencies(omega)
        n = harmonic_order(n)
        h = self._reset_part(w, n)
        if n == 1:
            h = self._with_par(h, w)
        elif self.c_pre is not None:
            h = self._response(self.c_pre, w, "c_pre") * h
        return h * self._linear_chain(n * w)

    def _s1(self, w: NDArray) -> NDArray[np.complex128]:
        return 1.0 / (1.0 + self.open_loop(w, 1))

    def _harmonic_factor(self, w: NDArray, n: int) -> NDArray[np.complex128]:
        """``-S_er,n = C_pos G_d S_bl |_{jn omega} H_n |q_1| exp(j n angle q_1)`` with
        ``q_1 = C_pre S_er,1`` the first harmonic of the reset element's input (Eq. 10-11)."""
        s1 = self._s1(w)
        nw = n * w
        chain = self._linear_chain(nw)
        s_bl = 1.0 / (1.0 + self._with_par(self.reset_bl(nw), nw) * chain)  # 1/(1 + L_bl(n w))
        l_n = self._reset_part(w, n) * chain
        q1 = s1 if self.c_pre is None else self._response(self.c_pre, w, "c_pre") * s1
        return l_n * s_bl * np.abs(q1) * np.exp(1j * n * np.angle(q1))

    def sensitivity(self, omega: ArrayLike, n: int = 1) -> NDArray[np.complex128]:
        """``S_er,n`` from reference to error (paper Eq. 10).

        ``S_er,1 = 1/(1 + L_1)``; for ``n > 1``
        ``S_er,n = -L_n S_bl(jn omega) |S_er,1| exp(j n angle S_er,1)`` (with
        ``C_pre``: ``-C_pos G_d S_bl|_{jn omega} H_n |q_1| exp(j n angle q_1)``,
        ``q_1 = C_pre S_er,1``).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.
        n : int
            Harmonic order [-], >= 1.

        Returns
        -------
        ndarray of complex
            ``S_er,n``: the n-th harmonic of ``e`` for ``r = sin(omega t)``, the
            shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0, ``n`` is not
            an integer >= 1, or (measured data) ``n omega`` is outside the measured range.

        Examples
        --------
        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> S1, T1 = loop.sensitivity([200.0]), loop.complementary([200.0])
        >>> np.abs(S1).round(4).tolist(), np.abs(S1 + T1).round(12).tolist()
        ([0.562], [1.0])
        >>> np.abs(loop.sensitivity([200.0], 3)).round(4).tolist()
        [0.0588]
        """
        w = as_frequencies(omega)
        n = harmonic_order(n)
        return self._s1(w) if n == 1 else -self._harmonic_factor(w, n)

    def complementary(self, omega: ArrayLike, n: int = 1) -> NDArray[np.complex128]:
        """``T_yr,n`` from reference to output (paper Eq. 11); ``T_yr,1 = L_1 S_er,1``.

        For ``n > 1``, ``T_yr,n = L_n S_bl(jn omega) |S_er,1| exp(j n angle S_er,1)
        = -S_er,n``.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.
        n : int
            Harmonic order [-], >= 1.

        Returns
        -------
        ndarray of complex
            ``T_yr,n``: the n-th harmonic of ``y`` for ``r = sin(omega t)``, the
            shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0, or ``n`` is not
            an integer >= 1.

        Examples
        --------
        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> np.abs(loop.complementary([1.0, 200.0])).round(3).tolist()
        [1.0, 0.56]
        >>> bool(np.allclose(loop.complementary([200.0], 3), -loop.sensitivity([200.0], 3)))
        True
        """
        w = as_frequencies(omega)
        n = harmonic_order(n)
        if n == 1:
            l1 = self.open_loop(w, 1)
            return l1 / (1.0 + l1)
        return self._harmonic_factor(w, n)

    # -- characteristics -----------------------------------------------------------------
    def margins(self, omega: ArrayLike) -> LoopMargins:
        """Crossover ``omega_b`` and margins of ``L_1``, located on ``omega`` and refined.

        ``omega`` must be increasing and bracket the 0 dB crossing; see
        :func:`resetlab.margins.loop_margins` for the definitions.

        Parameters
        ----------
        omega : array_like, 1-D
            Strictly increasing angular frequencies [rad/s], > 0, dense enough that
            the phase of ``L_1`` changes by less than pi between neighbours.

        Returns
        -------
        LoopMargins
            ``omega_b`` [rad/s], ``phase_margin`` [rad], ``gain_margin`` [ratio] and
            ``omega_pc`` [rad/s]; ``omega_c`` is None (see :meth:`bandwidth`).

        Raises
        ------
        ValueError
            If the grid is not strictly increasing or does not hold the 0 dB crossing.

        Examples
        --------
        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> m = loop.margins(np.geomspace(1.0, 1e5, 2000))
        >>> round(m.omega_b, 1), round(float(np.rad2deg(m.phase_margin)), 1)
        (198.9, 125.9)
        >>> round(m.gain_margin, 2), round(m.omega_pc, 1)
        (2.62, 1393.3)
        """
        return loop_margins(omega, lambda x: self.open_loop(x, 1))

    def bandwidth(self, omega: ArrayLike, band_db: float = 3.0) -> float:
        """Closed-loop bandwidth ``omega_c``: where ``|T_yr,1|`` first leaves +-``band_db`` dB.

        Scanning up ``omega`` (increasing, starting where ``|T_yr,1|`` is inside
        the band), the first frequency where ``|T_yr,1|`` drops below
        ``-band_db`` or rises above ``+band_db`` [rad/s]
        (:func:`resetlab.margins.bandwidth`, refined).

        Parameters
        ----------
        omega : array_like, 1-D
            Strictly increasing angular frequencies [rad/s], > 0, starting inside the band.
        band_db : float
            Half-width of the band [dB], > 0.

        Returns
        -------
        float
            ``omega_c`` [rad/s].

        Raises
        ------
        ValueError
            If the grid is not strictly increasing, ``band_db`` is not > 0, or
            ``|T_yr,1|`` starts outside the band or never leaves it.

        Examples
        --------
        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> round(loop.bandwidth(np.geomspace(1.0, 1e5, 2000)), 1)
        116.0
        """
        return bandwidth(omega, lambda x: self.complementary(x, 1), band_db)

    # -- pseudo-sensitivity [vanEijk2025] -------------------------------------------------
    def _lure(self, x: NDArray, d_r: float) -> tuple:
        """``G_wz, G_uz, G_wy, G_uy`` of the Lur'e form at ``x`` [vanEijk2025]: the linear
        part seen by the reset element without its feedthrough (``D_R`` joins ``C_par``)."""
        p = self._linear_chain(x)
        par = self._response(self.c_par, x, "c_par")
        pre = self._response(self.c_pre, x, "c_pre")
        par = d_r if par is None else par + d_r
        g_wz = 1.0 / (1.0 + p * (par if pre is None else pre * par))
        g_uz = -p * g_wz
        if pre is None:
            return g_wz, g_uz, g_wz, g_uz
        return g_wz, g_uz, pre * g_wz, pre * g_uz

    def pseudo_sensitivity(self, omega: ArrayLike, n_harmonics: int = 9,
                           samples_per_period: int = 1024) -> PseudoSensitivity:
        """Pseudo-sensitivity, predicted resets per period, sigma_2, sigma_t, sigma_d [vanEijk2025].

        Lur'e form: with ``P = C_pos G_d`` and ``C_par' = C_par + D_R``,
        ``G_wz = 1/(1 + P C_pre C_par')``, ``G_uz = -P G_wz``, ``G_wy = C_pre G_wz``,
        ``G_uy = C_pre G_uz``, and ``H_n`` of the reset part (``D_R = 0``):
        ``S1_wy = G_wy/(1 - G_uy H_1)``, ``S1_wz = G_wz + G_uz H_1 S1_wy``,
        ``Psi_n = H_n S1_wy e^{j(n-1) angle S1_wy}/(1 - G_uy(n w) R_bl0(n w))``,
        ``Sn_wz = G_uz(n w) Psi_n``, ``Sn_wy = G_uy(n w) Psi_n``. The error ``e`` and the
        trigger ``q(t) = sum_n C_s(jn w) Sn_wy`` are rebuilt over one period: the peak
        of ``|e|`` is the pseudo-sensitivity, the zero crossings of ``q`` the resets.

        Parameters
        ----------
        omega : array_like
            Reference angular frequencies [rad/s], finite and > 0 (flattened).
        n_harmonics : int
            Highest harmonic order kept [-], >= 1 (odd orders ``1, 3, ...`` up to it).
        samples_per_period : int
            Samples of the period on which ``e`` and the trigger are rebuilt, at least
            four per period of the highest harmonic (``4 n_harmonics``), so that every
            zero crossing of the rebuilt trigger is resolved.

        Returns
        -------
        PseudoSensitivity
            ``S`` (error harmonics, the first equal to :meth:`sensitivity`), the peak
            error, the predicted resets per period, ``sigma2``, the trigger's
            harmonics, ``harmonics_used`` and (on access) ``sigma_t``, ``sigma_d``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0 or (measured data)
            outside the measured range, ``n_harmonics`` is not an integer >= 1, or
            ``samples_per_period`` is not an integer >= ``4 n_harmonics``.

        Notes
        -----
        Harmonics grow with ``n`` where the loop gain falls steeply (``|S_n|`` rises as
        ``(n omega)^4`` below crossover on a double integrator), so at low frequency nine
        harmonics can miss extra crossings that 31 or 41 find: raise ``n_harmonics`` when
        counting resets well below crossover.

        Where a block is measured data, a harmonic ``n omega`` above the data's range
        is left out at that frequency (its row of ``S`` is 0 there) and
        ``harmonics_used`` says how many orders were used; nothing is extrapolated.

        References
        ----------
        van Eijk, Kostic and HosseinNia (2025), the pseudo-sensitivity of general
        zero-crossing reset control systems [vanEijk2025].

        Examples
        --------
        Two resets per period at 300 rad/s, as the HOSIDF assumes; at 100 rad/s
        the trigger crosses zero six times per period (multiple resets):

        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> ps = loop.pseudo_sensitivity([100.0, 300.0])
        >>> ps.harmonics.tolist(), ps.resets_per_period.tolist(), ps.harmonics_used.tolist()
        ([1, 3, 5, 7, 9], [6, 2], [5, 5])
        >>> bool(np.allclose(ps.S[0], loop.sensitivity([100.0, 300.0])))
        True
        """
        w = as_frequencies(omega).reshape(-1)
        n_harmonics = harmonic_order(n_harmonics, "n_harmonics")
        orders = np.arange(1, n_harmonics + 1, 2)
        count(samples_per_period, "samples_per_period", 4 * int(orders[-1]))
        top = self.frequency_range()[1]
        covered = [np.ones(w.shape, bool) if np.isinf(top)
                   else n * w <= top * (1 + 1e-12) for n in orders]
        if self.reset is None:  # linear loop: R = 1, no harmonics
            s1 = self._s1(w)
            pre = self._response(self.c_pre, w, "c_pre")
            rows = [s1] + [np.zeros_like(w, dtype=complex)] * (orders.size - 1)
            q_rows = [s1 if pre is None else pre * s1] + rows[1:]
            return self._pseudo_result(w, orders, np.vstack(rows), np.vstack(q_rows),
                                       covered, samples_per_period)
        part = self.reset.without_feedthrough()
        g_wz, g_uz, g_wy, g_uy = self._lure(w, self.reset.D_R)
        h1 = hosidf(part, w, 1, self.shaping)
        s1_wy = g_wy / (1.0 - g_uy * h1)
        rows, wy_rows = [g_wz + g_uz * h1 * s1_wy], [s1_wy]
        for n, ok in zip(orders[1:], covered[1:], strict=True):
            row, wy = np.zeros_like(w, dtype=complex), np.zeros_like(w, dtype=complex)
            sel = slice(None) if ok.all() else ok
            x = w[sel]
            gn_wz, gn_uz, gn_wy, gn_uy = self._lure(n * x, self.reset.D_R)
            r0 = evaluate(part.base_linear, n * x)
            psi = (hosidf(part, x, int(n), self.shaping) * s1_wy[sel]
                   * np.exp(1j * (n - 1) * np.angle(s1_wy[sel])) / (1.0 - gn_uy * r0))
            row[sel], wy[sel] = gn_uz * psi, gn_uy * psi
            rows.append(row)
            wy_rows.append(wy)
        S = np.vstack(rows)
        # C_pre = 1: the reset element's input is e itself (S_wy = S_wz)
        q = S if self.c_pre is None else np.vstack(wy_rows)
        if self.shaping is not None:
            q = np.vstack([np.where(ok, evaluate(self.shaping, np.where(ok, n * w, w)), 0) * qn
                           for n, ok, qn in zip(orders, covered, q, strict=True)])
        return self._pseudo_result(w, orders, S, q, covered, samples_per_period)

    def _pseudo_result(self, w: NDArray, orders: NDArray, S: NDArray, q: NDArray,
                       covered: list, samples: int) -> PseudoSensitivity:
        """Peak error, trigger zero crossings and sigma_2 from the harmonics of ``e`` and ``q``."""
        sigma2 = (np.sqrt(np.sum(np.abs(S) ** 2, axis=0)) - np.abs(S[0])) / np.abs(S[0])
        peak, n_r = _over_period(S, q, orders, samples)
        used = np.sum(np.vstack(covered), axis=0).astype(int)
        return PseudoSensitivity(w, orders, S, peak, n_r, sigma2, q, used, samples)

    # -- stability ------------------------------------------------------------------------
    def theta_n(self, omega: ArrayLike) -> NDArray[np.float64]:
        """Angle ``theta_N`` [rad] of the frequency-domain reset stability test [Hosseini2026s].

        With ``L = C_pre C_pos G_d``: ``M_1 = 1 + L (R_bl + C_par)``,
        ``M_2 = L C_s (R_bl - D_R)``, ``M_3 = (1 + L (C_par + D_R)) (R_bl - D_R)`` and
        ``theta_N = atan2(Re(conj(M_1) M_3), Re(conj(M_1) M_2))`` on
        ``[-pi/2, 3 pi/2)`` (:func:`resetlab.stability.theta_n`; the toolbox's
        ``theta_deg`` in radians).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0; any shape.

        Returns
        -------
        ndarray of float
            ``theta_N`` [rad], the shape of ``omega``.

        Raises
        ------
        ValueError
            If the loop has no reset element or one with more than one state (the
            test is for first-order reset elements), or ``omega`` is not valid.
        """
        w = as_frequencies(omega)
        if self.reset is None or self.reset.n_states != 1:
            got = "none" if self.reset is None else f"{self.reset.n_states} states"
            raise ValueError(f"theta_N is defined for a loop with a first-order (one-state) "
                             f"reset element; got {got}")
        l_lin = self._linear_chain(w)
        pre = self._response(self.c_pre, w, "c_pre")
        if pre is not None:
            l_lin = pre * l_lin
        par = self._response(self.c_par, w, "c_par")
        c_s = self._response(self.shaping, w, "shaping")
        return theta_n(l_lin, self.reset_bl(w), self.reset.D_R,
                       0.0 if par is None else par, 1.0 if c_s is None else c_s)

    def reset_stability(self, omega: ArrayLike) -> ResetStability:
        """The sufficient frequency-domain stability test of the reset loop [Hosseini2026s].

        Certified when ``theta_N`` (:meth:`theta_n`) on the grid spans less than ``pi``
        and lies in ``(-pi/2, pi)`` or in ``(0, 3 pi/2)``, and the base-linear closed
        loop is stable (checked on the realisation when every block has one; not
        checked for measured data, which the result says).

        Parameters
        ----------
        omega : array_like, 1-D
            Angular frequencies [rad/s] > 0, from well below to well above crossover.

        Returns
        -------
        ResetStability
            The angles, their spread, the verdict and its reason.

        Raises
        ------
        ValueError
            As :meth:`theta_n`; and if ``omega`` does not span the base-linear loop's
            crossover (from half its first crossing of ``|L_bl| = 1`` to twice its last),
            which the certificate depends on: the message says what is missing.

        Notes
        -----
        A sufficient condition for a first-order reset element with zero-crossing
        resets, checked on the grid only: failing it does not prove instability.

        References
        ----------
        A. Hosseini and S. H. HosseinNia, "Stability Analysis of Control Systems with
        First-order Reset Elements, a Frequency-Domain Approach", IEEE Access 14 (2026)
        [Hosseini2026s].

        Examples
        --------
        >>> import control as ct
        >>> import numpy as np
        >>> import resetlab as rl
        >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
        >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
        >>> loop = rl.ResetLoop(G, cg, c_pos=rl.pi_controller(0.3, 600.0))
        >>> v = loop.reset_stability(np.geomspace(1.0, 1e5, 2000))
        >>> v.base_linear_stable
        True
        """
        w = as_frequencies(omega).reshape(-1)
        theta = self.theta_n(w)
        stable = None
        if not any(isinstance(b, ct.FrequencyResponseData) for b in self.blocks):
            stable = self._base_linear_stable()
        return reset_stability(w, theta, base_linear_stable=stable,
                               loop_gain=self.base_linear_open_loop(w))

    def _realisation(self, block, name: str) -> ct.StateSpace:
        if isinstance(block, ct.FrequencyResponseData):
            raise TypeError(f"the stability check needs a model of {name}, not measured "
                            "frequency-response data; pass check_stability=False")
        return ct.ss(block)

    def base_linear_closed_loop(self) -> ct.StateSpace:
        """State-space ``T_bl`` from ``r`` to ``y`` with ``R_bl`` in place of the reset element.

        The plant's realisation is used (a delay by its Pade approximation).

        Returns
        -------
        control.StateSpace

        Raises
        ------
        TypeError
            If a block is frequency-response data or the plant has no ``realisation()``.
        """
        realise = getattr(self.plant, "realisation", None)
        if isinstance(self.plant, ct.FrequencyResponseData) or (
                not isinstance(self.plant, ct.LTI) and realise is None):
            raise TypeError("the stability check needs a plant model with a realisation; "
                            "pass check_stability=False for measured frequency-response data")
        g = ct.ss(self.plant) if isinstance(self.plant, ct.LTI) else realise()
        inner = g if self.damping is None else ct.feedback(
            g, self._realisation(self.damping, "damping"))
        r_bl = 1 if self.reset is None else self.reset.base_linear
        if self.c_par is not None and self.reset is None:
            r_bl = ct.ss([], [], [], 1.0)  # R = 1 as a system, to sum with C_par
        if self.c_par is not None:
            r_bl = ct.parallel(ct.ss(r_bl), self._realisation(self.c_par, "c_par"))
        if self.c_pre is not None:
            r_bl = ct.ss(r_bl) * self._realisation(self.c_pre, "c_pre")
        path = r_bl if self.c_pos is None else r_bl * self._realisation(self.c_pos, "c_pos")
        return ct.feedback(ct.ss(path * inner), 1)

    def closed_loop_poles(self) -> NDArray[np.complex128]:
        """Poles of :meth:`base_linear_closed_loop`.

        Returns
        -------
        ndarray of complex
            The poles [rad/s] (s-plane).

        Raises
        ------
        TypeError
            If a block has no realisation.
        """
        return np.linalg.eigvals(self.base_linear_closed_loop().A)

    def _unstable_poles(self, tol: float) -> NDArray[np.complex128]:
        poles = self.closed_loop_poles()
        scale = np.maximum(np.abs(poles), 1.0)
        return poles[poles.real >= -tol * scale]

    def _base_linear_stable(self, tol: float = 1e-9) -> bool:
        return self._unstable_poles(tol).size == 0

    def check_stable(self, tol: float = 1e-9) -> None:
        """Raise :class:`UnstableLoopError` if a base-linear closed-loop pole has Re >= -tol.

        A loop with a block given as frequency-response data cannot be checked: a
        warning says so.

        Parameters
        ----------
        tol : float
            Relative margin [-], finite and >= 0: a pole ``p`` counts as unstable if
            ``Re p >= -tol max(|p|, 1)``.

        Raises
        ------
        UnstableLoopError
            If a pole is in (or within ``tol`` of) the closed right half-plane.
        TypeError
            If the plant has no realisation, or ``tol`` is not a real number.
        ValueError
            If ``tol`` is not finite or negative (a NaN would pass every pole).

        Warns
        -----
        UserWarning
            If a block is frequency-response data (nothing is checked).
        """
        tol = positive_scalar(tol, "tol", unit="-", allow_zero=True)
        frd = [n for n, b in zip(("plant", "damping", "c_pre", "c_par", "c_pos", "shaping"),
                                 self.blocks, strict=True)
               if isinstance(b, ct.FrequencyResponseData)]
        if frd:
            warnings.warn(f"{', '.join(frd)} {'is' if len(frd) == 1 else 'are'} "
                          "frequency-response data: closed-loop stability is not checked",
                          stacklevel=3)
            return
        bad = self._unstable_poles(tol)
        if bad.size:
            raise UnstableLoopError(
                f"the base-linear closed loop is unstable: {bad.size} pole(s) with Re >= 0, "
                f"e.g. {bad[np.argmax(bad.real)]:.6g} rad/s")


class DualLoop(ResetLoop):
    """The paper's dual-loop reset control system (Fig. 2), a special :class:`ResetLoop`.

    ``C_pre = 1``, no ``C_par``, and the tracking controller ``C_t`` as ``C_pos``.

    Parameters
    ----------
    plant : control.LTI or plant object
        ``G(s)``: any python-control SISO LTI (a ``FrequencyResponseData`` of
        measured data included) or an object following the plant protocol of
        :mod:`resetlab.plant`, such as :class:`resetlab.plant.ModalPlant`.
    damping : control.LTI or None
        Inner-loop damping controller ``C_d(s)`` (``u = u_t - C_d y``).
    tracking : control.LTI
        Linear part ``C_t(s)`` in series after the reset element (:attr:`tracking`,
        the same block as ``c_pos``).
    reset : ResetElement or CgLp, optional
        Reset element including its feedthrough ``D_R``; None for a linear loop. A
        CgLp's linear part goes in series before ``C_t``.
    shaping : control.LTI, optional
        Shaping filter ``C_s(s)`` in the reset-trigger path (needs ``reset``).
    check_stability : bool
        Raise :class:`UnstableLoopError` if the base-linear closed loop is
        unstable (needs a realisation of the plant).

    Raises
    ------
    TypeError
        If ``plant`` is neither a python-control LTI nor a plant object, a
        controller is not a python-control LTI, or ``reset`` is not a
        :class:`~resetlab.reset.ResetElement` or CgLp; with ``check_stability``, if
        the plant has no realisation.
    ValueError
        If a block is not SISO continuous-time, ``shaping`` is given without ``reset``,
        or ``shaping`` is identically zero (the element would never reset).
    UnstableLoopError
        With ``check_stability``, if the base-linear closed loop is unstable.

    See Also
    --------
    ResetLoop : the general structure and every analysis method.

    Notes
    -----
    The describing-function analysis is the paper's Eq. (8)-(12); the
    pseudo-sensitivity follows van Eijk, Kostic and HosseinNia (2025).

    Examples
    --------
    The same loop as the :class:`ResetLoop` example, in the paper's terms:

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> m = loop.margins(np.geomspace(1.0, 1e5, 2000))
    >>> round(m.omega_b, 1), round(float(np.rad2deg(m.phase_margin)), 1)
    (198.9, 125.9)
    """

    def __init__(self, plant, damping, tracking, reset=None, shaping=None,
                 check_stability: bool = True) -> None:
        super().__init__(plant, reset, c_pos=siso_lti(tracking, "tracking"), shaping=shaping,
                         damping=damping, check_stability=check_stability)

    @property
    def tracking(self) -> ct.LTI:
        """``C_t``: the post-filter ``c_pos`` under the paper's name."""
        return self.c_pos

    @tracking.setter
    def tracking(self, value: ct.LTI) -> None:
        self.c_pos = siso_lti(value, "tracking")
