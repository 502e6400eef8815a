"""Discretisation of a reset control loop as a sampled controller runs it.

The closed loop of a :class:`~resetlab.loop.ResetLoop` (the general zero-crossing
structure; the paper's :class:`~resetlab.loop.DualLoop`, Fig. 2, is its special
case) is simulated as the paper's FPGA runs it, one sample of ``dt`` (30 us) at a
time:

- measurement ``y_m = y + n`` (``n`` Gaussian noise, optional), error
  ``e = r - y_m``, reset-element input ``e_r = C_pre e`` and trigger
  ``e_s = C_s e_r`` (``e_r = e`` without ``C_pre``, ``e_s = e_r`` without a
  shaping filter);
- reset element ``u_r = R(e_r)`` (its feedthrough ``D_R`` included; ``R = 1``
  for a linear loop), ``v = u_r + C_par e_r``, ``u_t = C_pos v``, plant input
  ``u = u_t - C_d y_m + d`` (``d`` an input disturbance, optional), held
  constant over the sample (zero-order hold);
- the plant ``G`` from ``u`` to ``y``.

A missing block is 1 for ``C_pre`` and ``C_pos``, 0 for ``C_par``, and absent for
``C_d`` and ``C_s``. For a DualLoop, ``C_pre = 1``, no ``C_par`` and
``C_pos = C_t``: the loop of paper Fig. 2, whose absent blocks add no state and no
term to the matrices or the sums (a ``C_pre`` of 1 gives the reset element ``e``
itself).

**Controllers.** ``C_pre``, ``C_par``, ``C_pos``, ``C_d``, ``C_s`` and the flow
of the reset element are discretised with Tustin by python-control
(``sample_system(sys, dt, 'tustin')``, i.e. ``scipy.signal.cont2discrete``
'bilinear'); a static gain (a number given as a block) stays that gain. The
linear blocks are first given a diagonally balanced realisation, which changes
no transfer function: python-control realises a transfer function in
companion form, whose entries span more than 20 decades for the paper's
seventh-order ``C_t`` and ``C_s`` (Tustin on it is ill-conditioned,
reciprocal condition 1e-39). The plant's state space is balanced too before
its ZOH (on the companion form the ZOH model loses 7 digits). A block given as
measured frequency-response data has no realisation and is refused.

**What the reset means in discrete time.** With ``M = I - (dt/2) A_R``,
Tustin gives ``A_d = M^-1 (I + (dt/2) A_R)``, ``B_d = dt M^-1 B_R``,
``C_d = C_R M^-1``, ``D_d = D_R + (dt/2) C_R M^-1 B_R``. Its state ``x_d`` is
not the continuous state ``x``: the trapezoidal estimate of ``x`` at sample
``k`` is ``x = M^-1 (x_d + (dt/2) B_R e_r) = M^-1 x_d + (B_d/2) e_r`` (then
``u_r = C_d x_d + D_d e_r = C_R x + D_R e_r`` exactly), with ``e_r`` the reset
element's own input. A reset at sample ``k`` maps that estimate,
``x <- A_rho x``, and back, ``x_d = M x - (dt/2) B_R e_r``, so that the reset
means what it means in continuous time: for ``gamma = 0`` the output right
after a reset is ``u_r = D_R e_r``. The reset is applied at
sample ``k`` when the sampled trigger changes sign (``e_s[k-1]`` and
``e_s[k]`` strictly opposite; an exact zero carries the previous sign, as in
:func:`resetlab.signals.sign_changes`), and only where it changes the state
(``(A_rho - I) x != 0``, paper Eq. 2); only such samples are reset instants.

**Plant.** What a plant object must provide is the plant protocol of
:mod:`resetlab.plant` (its module docstring). Every plant given with a delay,
i.e. with ``undelayed()`` and ``delay`` (a :class:`~resetlab.plant.ModalPlant`,
a :class:`~resetlab.plant.DelayedPlant` wrapping any python-control model, or
another object following the protocol), is discretised the same way, exactly: zero-order hold
of the undelayed state space (matrix exponential) and the delay split into
``m`` whole samples (a buffer) and a fraction ``theta`` (modified z-transform,
``x[k+1] = Phi x[k] + Gamma_a u[k-m-1] + Gamma_b u[k-m]`` with
``Gamma_b = int_0^{dt-theta} e^{A s} ds B`` and
``Gamma_a = e^{A (dt-theta)} int_0^theta e^{A s} ds B``, both from an augmented
matrix exponential). The zero-order hold itself delays by about ``dt/2``
relative to a continuous model, and the model's delay ``tau`` describes the
sampled system it was calibrated on, so the discrete plant applies
``tau - dt/2`` (a delay shorter than ``dt/2`` is refused). A plain
python-control plant has no delay to shorten: it is taken as it is (exact
ZOH, no delay), so the sampled loop then carries the hold's ``dt/2`` on top of
the model, as a real sampled system would. To simulate a python-control model
whose delay already describes the sampled system (e.g. a tf with a Pade
approximation of a measured delay), give the model and the delay as
``DelayedPlant(system, delay)`` instead. Every plant must be strictly proper.

**A long delay: a ring buffer, not refused.** The buffer ``u[k-1], ..., u[k-m-1]`` is part
of the closed loop's state (one state per sample) for a delay of up to
:data:`STATE_DELAY_LIMIT` (64) whole samples: the suite's stage (200 us, ``m = 6`` at
30 us) among them, whose numbers are unchanged bit for bit. A longer
delay (as states, a kernel of straight-line code with a few lines per state: its first
run took 25 s for 100 samples, 72 s for 300 and 10 minutes for 1000 on the project's
machine) keeps the buffer's first 1 to 4 samples and its last 1
to 5 (the plant's inputs ``q[m-1]``, ``q[m]`` among them) as states, and its middle, a
multiple of 4 samples (``ClosedLoopMatrices.ring_delay``), in a ring buffer of the
kernel (:mod:`resetlab.sim.kernel`): the same delay line, simulated exactly, in a kernel
whose size does not depend on the delay (one compiled kernel serves every long delay of
a loop with the same ``m mod 4``). The matrices are those of the all-states loop with
the ring's rows and columns taken out (:meth:`ClosedLoopMatrices.expanded` puts them
back, entry for entry), and the kernel's sums are the same; only the outputs' products
``H F`` and ``H G`` (taken by BLAS over fewer columns) may differ in the last bit. The
ring's samples still count in the divergence check, and
:meth:`DiscreteLoop.closed_loop_poles` finds the poles of the whole loop.

**Sampling checked.** Tustin maps the closed left half-plane one to one onto the closed
unit disk (``s = (2/dt)(z - 1)/(z + 1)``): a block keeps its stability and its DC gain
whatever its frequencies, but a continuous frequency ``omega`` lands at
``(2/dt) atan(omega dt/2)``, always below the Nyquist frequency ``pi/dt``. A controller
block (``C_pre``, ``C_s``, ``C_par``, ``C_pos``, ``C_d``, the reset element's flow)
with a pole or a zero (a notch's frequency) at or above Nyquist is thus distorted, not
wrong: :func:`discretise` warns (:class:`~resetlab.warnings.SamplingWarning`, naming the
block, the frequency and Nyquist) and goes on. The plant is exact (ZOH) at every
frequency and is not checked. The paper's blocks lie below 8 kHz, half the 16.7 kHz
Nyquist frequency of 30 us.

**Residual against the continuous analysis.** :meth:`DiscreteLoop.base_linear_open_loop`
evaluates ``L_bl(e^{j omega dt})`` from the discrete blocks. For the paper's
Case 7 controllers around the test plant of ``tests/test_simulate.py``
(710/1150/2582 Hz modes, tau = 150 us, 3 kHz lag; 3000 log-spaced points
from 1 Hz) it differs from :meth:`resetlab.loop.DualLoop.base_linear_open_loop`
by at most 0.0065 dB and 0.070 deg up to 1 kHz, and by 6.1 dB and 64 deg up
to 3 kHz. The large values sit at the 2582 Hz notch of ``C_t`` (Q 40/5):
Tustin without prewarping maps ``omega`` to ``(2/dt) atan(omega dt/2)``, which
moves the notch to about 2531 Hz (below 2.4 kHz the residual stays under
1.6 dB and 4.7 deg). The plant alone (ZOH, delay ``tau - dt/2``) is within
0.12 dB (the hold's sinc droop) and 0.020 deg of ``G(j omega)`` up to 3 kHz.
``tests/test_simulate.py`` asserts these bounds.

The assembled closed loop is run by :mod:`resetlab.sim.kernel`; :mod:`resetlab.sim.run`
holds the public run functions. ``tests/test_resetloop_sim.py`` checks the general
structure against its frequency-domain analysis (a ResetLoop equal to its DualLoop bit
for bit, ``D_R`` moved into ``C_par``, a static ``C_pre``, and the reset-control
toolbox's free-mass loop with and without its nonlinearity-shaping filters).
"""

from __future__ import annotations

import contextlib
import threading
import warnings
from collections import OrderedDict
from collections.abc import Iterator, Sequence
from dataclasses import KW_ONLY, dataclass, field

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import eigvals, expm, matrix_balance

from .._fingerprint import fingerprint
from .._validate import as_frequencies, positive_scalar, siso_lti
from ..loop import DualLoop, ResetLoop
from ..reset import ResetElement
from ..warnings import SamplingWarning

__all__ = ["STATE_DELAY_LIMIT", "ClosedLoopMatrices", "DiscretePlant", "DiscreteLoop",
           "discretise", "discretise_reset_element", "sampling_unchecked",
           "shared_discretisation"]


# -- discrete blocks ----------------------------------------------------------------------
# (eq=False on the dataclasses here: they hold arrays, so they compare by identity)
@dataclass(frozen=True, eq=False)
class DiscretePlant:
    """Zero-order-hold plant with an exact delay of ``m`` samples plus a fraction.

    ``x[k+1] = phi x[k] + gamma_a u[k-m-1] + gamma_b u[k-m]``, ``y[k] = c x[k]``.

    Attributes
    ----------
    dt : float
        Sample time [s].
    phi : ndarray, (n, n)
    gamma_a, gamma_b, c : ndarray, (n,)
    delay_samples : int
        Whole samples ``m`` of the applied delay.
    delay : float
        Applied delay ``m dt + theta`` [s] (``tau - dt/2`` for a delayed plant, 0 otherwise).
    """

    dt: float
    phi: NDArray[np.float64]
    gamma_a: NDArray[np.float64]
    gamma_b: NDArray[np.float64]
    c: NDArray[np.float64]
    delay_samples: int
    delay: float

    @property
    def n_states(self) -> int:
        """Number of plant states ``n``."""
        return self.phi.shape[0]

    @property
    def n_buffer(self) -> int:
        """Length of the input buffer ``u[k-1], ..., u[k-m-1]`` (trimmed where unused)."""
        return self.delay_samples + int(np.any(self.gamma_a != 0))

    def frequency_response(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``G_d(e^{j omega dt}) = c (zI - phi)^-1 (gamma_a z^-(m+1) + gamma_b z^-m)``.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0.

        Returns
        -------
        ndarray of complex
            The discrete plant's response at ``z = e^{j omega dt}``, the shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0.
        """
        w = as_frequencies(omega)
        z = np.exp(1j * w.reshape(-1) * self.dt)
        if self.n_states == 0:
            return np.zeros(w.shape, dtype=complex)
        m = self.delay_samples
        drive = (self.gamma_a[None, :] * z[:, None] ** (-m - 1)
                 + self.gamma_b[None, :] * z[:, None] ** (-m))
        res = z[:, None, None] * np.eye(self.n_states) - self.phi
        return (np.linalg.solve(res, drive[:, :, None])[:, :, 0] @ self.c).reshape(w.shape)


@dataclass(frozen=True, eq=False)
class ClosedLoopMatrices:
    """The closed loop as one linear discrete system plus the reset map.

    ``z[k+1] = F z[k] + G w[k]`` with ``w = (r, n, d)``; outputs
    ``(y, e, e_s, u_r, u) = H z + J w`` (in this order), the first three
    before and the last two after the reset at that sample, and the reset
    element's input ``e_r = H_er z + J_er w`` (before the reset; the rows of
    ``e`` where the loop has no ``C_pre``). The reset element's discrete state is
    ``z[reset_start : reset_start + reset_states]``; its continuous estimate is
    ``x = to_continuous @ x_d + half_input * e_r`` and
    ``x_d = to_discrete @ (x - half_input * e_r)`` maps back; ``gamma`` is the
    diagonal of ``A_rho``.

    Attributes
    ----------
    F, G : ndarray
        State update, ``(n_z, n_z)`` and ``(n_z, 3)``.
    H, J : ndarray
        Outputs ``(y, e, e_s, u_r, u)``, ``(5, n_z)`` and ``(5, 3)``.
    H_er, J_er : ndarray
        The reset element's input ``e_r``, ``(n_z,)`` and ``(3,)``.
    reset_start, reset_states : int
        Where the reset element's discrete states start in ``z``, and how many.
    to_continuous, to_discrete : ndarray
        ``M^-1`` and ``M = I - (dt/2) A_R``, ``(n_r, n_r)``.
    half_input : ndarray
        ``B_d/2``, ``(n_r,)``.
    gamma : ndarray
        Reset factors, ``(n_r,)``.
    ring_delay : int
        Samples of the plant's input delay held in the kernel's ring buffer instead of as
        states (0: none, the whole delay is states; see the module docstring, Plant):
        ``z[ring_target]`` is updated to ``z[ring_source]`` of ``ring_delay`` samples
        before (0 before the run's start), and its row of ``F`` and ``G`` is zero.
    ring_source, ring_target : int
        The delay-buffer states before and after the ring (-1 without a ring).

    Notes
    -----
    The arrays are read-only (the kernel packs them once per object,
    :func:`resetlab.sim.kernel.pack`). :meth:`expanded` gives the same loop with the ring's
    samples as states.
    """

    F: NDArray[np.float64]
    G: NDArray[np.float64]
    H: NDArray[np.float64]
    J: NDArray[np.float64]
    H_er: NDArray[np.float64]
    J_er: NDArray[np.float64]
    reset_start: int
    reset_states: int
    to_continuous: NDArray[np.float64]
    to_discrete: NDArray[np.float64]
    half_input: NDArray[np.float64]
    gamma: NDArray[np.float64]
    ring_delay: int = 0
    ring_source: int = -1
    ring_target: int = -1

    def __post_init__(self) -> None:
        for name in ("F", "G", "H", "J", "H_er", "J_er", "to_continuous", "to_discrete",
                     "half_input", "gamma"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def n_states(self) -> int:
        """Number of states ``n_z`` of the closed loop (the ring buffer's samples aside)."""
        return self.F.shape[0]

    def expanded(self) -> ClosedLoopMatrices:
        """The same closed loop with the ring buffer's samples as states (itself without one).

        The ``ring_delay`` states go between ``ring_source`` and ``ring_target``, each the
        one before it one sample later: the matrices of the loop as it was assembled with
        its whole delay as states, entry for entry.

        Returns
        -------
        ClosedLoopMatrices
            Without a ring buffer (``n_states + ring_delay`` states).
        """
        d, t = self.ring_delay, self.ring_target
        if d == 0:
            return self
        n = self.n_states
        old = np.concatenate([np.arange(t), np.arange(t, n) + d])  # where each state goes
        F = np.zeros((n + d, n + d))
        F[np.ix_(old, old)] = self.F
        F[np.arange(t, t + d + 1), np.arange(t - 1, t + d)] = 1.0  # source -> ring -> target
        G = np.zeros((n + d, 3))
        G[old] = self.G

        def wide(rows):
            out = np.zeros(rows.shape[:-1] + (n + d,))
            out[..., old] = rows
            return out

        start = self.reset_start + (d if self.reset_start >= t else 0)
        return ClosedLoopMatrices(F, G, wide(self.H), self.J, wide(self.H_er), self.J_er, start,
                                  self.reset_states, self.to_continuous, self.to_discrete,
                                  self.half_input, self.gamma)

    @property
    def reset_input_is_error(self) -> bool:
        """True when ``e_r`` has exactly the rows of ``e`` (no ``C_pre``, or ``C_pre = 1``)."""
        return bool(np.array_equal(self.H_er, self.H[1]) and np.array_equal(self.J_er, self.J[1]))


@dataclass(frozen=True, eq=False)
class DiscreteLoop:
    """A :class:`~resetlab.loop.ResetLoop` (DualLoop included) discretised at ``dt``.

    See the module docstring. Build it with :func:`discretise`. ``c_pre``,
    ``c_par``, ``c_pos``, ``damping`` and ``shaping`` are the Tustin-discretised
    python-control systems, ``reset_flow`` the Tustin-discretised base-linear
    reset element (its states keep their meaning), ``reset`` the continuous
    element; None where the loop has no such block. ``matrices`` holds the
    assembled closed loop the kernel runs.

    Attributes
    ----------
    dt : float
        Sample time [s].
    plant : DiscretePlant
        Zero-order-hold plant with its delay.
    c_pos, damping, shaping : control.StateSpace or None
        Tustin-discretised ``C_pos`` (a DualLoop's ``C_t``: also :attr:`tracking`),
        ``C_d`` and ``C_s``.
    reset : ResetElement or None
        The continuous reset element.
    reset_flow : control.StateSpace or None
        Tustin-discretised base-linear reset element.
    matrices : ClosedLoopMatrices
        The assembled closed loop.
    c_pre, c_par : control.StateSpace or None
        Tustin-discretised ``C_pre`` and ``C_par`` (keyword-only).
    """

    dt: float
    plant: DiscretePlant
    c_pos: ct.StateSpace | None
    damping: ct.StateSpace | None
    reset: ResetElement | None
    reset_flow: ct.StateSpace | None
    shaping: ct.StateSpace | None
    matrices: ClosedLoopMatrices = field(repr=False)
    _: KW_ONLY
    c_pre: ct.StateSpace | None = None
    c_par: ct.StateSpace | None = None

    @property
    def tracking(self) -> ct.StateSpace | None:
        """``C_t``: the discretised post-filter ``c_pos`` under the paper's name."""
        return self.c_pos

    def base_linear_open_loop(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Discrete ``L_bl = C_pre (R_bl + C_par) C_pos G/(1 + G C_d)`` at ``z = e^{j omega dt}``.

        The counterpart of :meth:`resetlab.loop.ResetLoop.base_linear_open_loop`
        for the loop as simulated (``R_bl C_t G/(1 + G C_d)`` for a DualLoop).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite and > 0.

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
        z = np.exp(1j * w * self.dt)
        g = self.plant.frequency_response(w)
        inner = g if self.damping is None else g / (1.0 + g * _response(self.damping, z))
        gain = _response(self.reset_flow, z)
        if self.c_par is not None:
            gain = gain + _response(self.c_par, z)
        if self.c_pre is not None:
            gain = _response(self.c_pre, z) * gain
        return gain * _response(self.c_pos, z) * inner

    def closed_loop_poles(self) -> NDArray[np.complex128]:
        """Poles of the base-linear discrete closed loop (eigenvalues of ``F``), z-plane.

        Returns
        -------
        ndarray of complex
            The poles [-]; all inside the unit circle for a stable loop.

        Notes
        -----
        With a plant delay held in the ring buffer (more than :data:`STATE_DELAY_LIMIT`
        samples) the poles are those of :meth:`ClosedLoopMatrices.expanded`, one per sample
        of the delay too: a dense eigenvalue problem of that size (seconds for a few
        thousand samples).
        """
        return np.linalg.eigvals(self.matrices.expanded().F)


def _response(sys: ct.StateSpace | None, z: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """``C (zI - A)^-1 B + D`` of a discrete SISO system (1 for None)."""
    if sys is None:
        return np.ones(z.shape, dtype=complex)
    d = complex(sys.D[0, 0])
    if sys.nstates == 0:
        return np.full(z.shape, d)
    zf = z.reshape(-1)
    res = zf[:, None, None] * np.eye(sys.nstates) - sys.A
    v = np.linalg.solve(res, np.broadcast_to(sys.B, (zf.size,) + sys.B.shape))
    return ((sys.C @ v)[:, 0, 0] + d).reshape(z.shape)


def _balanced(sys: ct.LTI) -> ct.StateSpace:
    """A diagonally balanced realisation of ``sys`` (same transfer function)."""
    ss = ct.ss(sys)
    n = ss.nstates
    if n == 0:
        return ss
    big = np.block([[ss.A, ss.B], [ss.C, np.zeros((1, 1))]])
    _, (scale, _) = matrix_balance(big, permute=False, separate=True)
    s = scale[:n] / scale[n]
    return ct.ss(ss.A * s[None, :] / s[:, None], ss.B / s[:, None], ss.C * s[None, :], ss.D)


def _tustin(sys: ct.LTI | None, dt: float, balance: bool = True) -> ct.StateSpace | None:
    """Tustin discretisation by python-control (after balancing, unless told not to)."""
    if sys is None:
        return None
    ss = _balanced(sys) if balance else ct.ss(sys)
    return ct.sample_system(ss, dt, method="tustin")


def _zoh_integrals(A: NDArray, B: NDArray, times: Sequence[float]) -> list[tuple[NDArray, NDArray]]:
    """``(e^{A t}, int_0^t e^{A s} ds B)`` for each ``t``, from one augmented exponential each."""
    n = A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = A, B[:, 0]
    out = []
    for t in times:
        E = expm(aug * t)
        out.append((E[:n, :n], E[:n, n]))
    return out


def _plant_model(plant: object) -> tuple[ct.StateSpace, float | None]:
    """Undelayed continuous state space and the delay to apply before the dt/2 split."""
    if hasattr(plant, "undelayed") and hasattr(plant, "delay"):
        return _balanced(plant.undelayed()), float(plant.delay)
    if isinstance(plant, ct.FrequencyResponseData) or not isinstance(plant, ct.LTI):
        raise TypeError("the plant must be a python-control state space or transfer function, "
                        "or a plant object with undelayed() and delay (ModalPlant, "
                        "DelayedPlant; the plant protocol of resetlab.plant); "
                        f"got {type(plant).__name__}")
    siso_lti(plant, "plant")
    return _balanced(plant), None


def _discrete_plant(plant: object, dt: float) -> DiscretePlant:
    """ZOH-exact plant with the delay ``tau - dt/2`` split into samples and a fraction."""
    ss, tau = _plant_model(plant)
    if np.any(ss.D != 0):
        raise ValueError(f"the plant must be strictly proper (D = 0) for a sampled loop; "
                         f"got D = {float(ss.D[0, 0])!r}")
    delay = 0.0 if tau is None else tau - dt / 2
    if delay < -1e-12 * dt:
        raise ValueError(f"plant delay tau={tau!r} s is shorter than dt/2={dt / 2!r} s: the "
                         "zero-order hold alone delays by dt/2, so tau - dt/2 cannot be applied")
    delay = max(delay, 0.0)
    m = int(np.floor(delay / dt))
    theta = delay - m * dt
    if theta > dt * (1 - 1e-9):
        m, theta = m + 1, 0.0
    elif theta < dt * 1e-9:
        theta = 0.0
    (phi, gam_b), (_, gam_th) = _zoh_integrals(ss.A, ss.B, [dt - theta, theta])
    gam_a = phi @ gam_th  # e^{A(dt-theta)} int_0^theta
    phi = _zoh_integrals(ss.A, ss.B, [dt])[0][0]
    return DiscretePlant(dt, phi, gam_a, gam_b, ss.C[0].copy(), m, m * dt + theta)


# -- assembly of the closed loop ----------------------------------------------------------
#: The blocks' states in ``z``, in this order after the plant and its delay buffer (signal
#: flow; an absent block has none, so a DualLoop's states sit where they always did).
_BLOCKS = ("c_pre", "shaping", "reset_flow", "c_par", "c_pos", "damping")


def _assemble(dt: float, plant: DiscretePlant, reset: ResetElement | None, reset_flow, *,
              c_pre=None, shaping=None, c_par=None, c_pos=None,
              damping=None) -> ClosedLoopMatrices:
    """``F, G, H, J`` of the closed loop from the discrete blocks (layout in the docstring).

    Every block is a discrete python-control state space or None (``C_pre``, ``C_pos``: 1;
    ``C_par``: 0; ``C_s``, ``C_d``: absent).
    """
    given = dict(c_pre=c_pre, shaping=shaping, reset_flow=reset_flow, c_par=c_par,
                 c_pos=c_pos, damping=damping)
    head, ring = _ring_split(plant)
    sizes = [plant.n_states, plant.n_buffer - ring] + [0 if given[b] is None
                                                       else given[b].nstates for b in _BLOCKS]
    off = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    nz = int(off[-1])
    sl = dict(zip(("plant", "buffer") + _BLOCKS,
                  (slice(off[i], off[i + 1]) for i in range(len(sizes))), strict=True))
    W = np.eye(3)  # rows: r, n, d

    def zrow(name, vec):
        row = np.zeros(nz)
        row[sl[name]] = vec
        return row

    def output(name, inp):  # C x + D inp (identity for a missing block)
        sys = given[name]
        if sys is None:
            return inp
        dd = float(sys.D[0, 0])
        return zrow(name, sys.C[0]) + dd * inp[0], dd * inp[1]

    y = (zrow("plant", plant.c), np.zeros(3))
    ym = (y[0], W[1])
    e = (-y[0], W[0] - W[1])
    er = output("c_pre", e)  # e itself without C_pre: the same rows, the same sums
    es, ur = output("shaping", er), output("reset_flow", er)
    if c_par is None:
        v = ur
    else:
        par = output("c_par", er)
        v = (ur[0] + par[0], ur[1] + par[1])
    ut = output("c_pos", v)
    ud = output("damping", ym) if damping is not None else (np.zeros(nz), np.zeros(3))
    u = (ut[0] - ud[0], ut[1] - ud[1] + W[2])
    F, G = np.zeros((nz, nz)), np.zeros((nz, 3))

    def drive(rows, vec, sig):  # rows += vec * sig
        F[rows] += np.outer(vec, sig[0])
        G[rows] += np.outer(vec, sig[1])

    _plant_rows(F, plant, sl["plant"], off[1], u, drive, head, ring)
    inputs = dict(c_pre=e, shaping=er, reset_flow=er, c_par=er, c_pos=v, damping=ym)
    for name in _BLOCKS:
        sys = given[name]
        if sys is not None and sys.nstates:
            F[sl[name], sl[name]] = sys.A
            drive(sl[name], sys.B[:, 0], inputs[name])
    H = np.vstack([s[0] for s in (y, e, es, ur, u)])
    J = np.vstack([s[1] for s in (y, e, es, ur, u)])
    q = int(off[1]) + head  # the ring's target: the buffer state after it
    rings = dict(ring_delay=ring, ring_source=q - 1, ring_target=q) if ring else {}
    return ClosedLoopMatrices(F, G, H, J, er[0], er[1],
                              *_reset_map(dt, reset, int(sl["reset_flow"].start)), **rings)


#: Whole samples of a plant's delay up to which its delay buffer is part of the closed loop's
#: state (the suite's loops: a few samples); a longer delay is held in a ring buffer.
STATE_DELAY_LIMIT = 64


def _ring_split(plant: DiscretePlant) -> tuple[int, int]:
    """``(head, ring)``: the delay-buffer states ``q[head : head + ring]`` held in the kernel's
    ring buffer instead of as states (``ring = 0``: none, for a delay of at most
    :data:`STATE_DELAY_LIMIT` whole samples). The ring starts at a state index that is a
    multiple of 4 and holds a multiple of 4 samples, so the kernel's sums over blocks of four
    states are the same as with the ring's samples as states; the plant's inputs ``q[m-1]``,
    ``q[m]`` stay after it."""
    m = plant.delay_samples
    if m <= STATE_DELAY_LIMIT:
        return 0, 0
    head = (-plant.n_states) % 4 or 4  # q[0] (the input u itself) and up to a multiple of 4
    ring = (m - 1 - head) // 4 * 4
    return (head, ring) if ring > 0 else (0, 0)


def _plant_rows(F, plant: DiscretePlant, rows: slice, q0: int, u, drive, head: int = 0,
                ring: int = 0) -> None:
    """Plant and delay-buffer rows: ``x+ = phi x + gamma_a u[k-m-1] + gamma_b u[k-m]``.

    Buffer state ``q[i]`` (``u[k-1-i]``) is the column ``q0 + i``, or ``q0 + i - ring`` after
    the ``ring`` states from ``q[head]`` that the ring buffer holds (:func:`_ring_split`);
    the state after them, ``q[head + ring]``, has no row: the ring feeds it."""
    m, nb = plant.delay_samples, plant.n_buffer

    def col(i):
        return q0 + (i if i < head or not ring else i - ring)

    F[rows, rows] = plant.phi
    if m == 0:
        drive(rows, plant.gamma_b, u)  # u[k] itself
    else:
        F[rows, col(m - 1)] += plant.gamma_b  # buffer q[i] holds u[k-1-i]
    if nb > m:
        F[rows, col(m)] += plant.gamma_a
    if nb:
        drive(slice(q0, q0 + 1), np.ones(1), u)
        for i in range(1, nb):
            if not ring or not head <= i <= head + ring:  # the ring's samples and its target
                F[col(i), col(i - 1)] = 1.0


def _reset_map(dt: float, reset: ResetElement | None, start: int) -> tuple:
    """``reset_start, reset_states, M^-1, M, B_d/2, gamma`` with ``M = I - (dt/2) A_R``."""
    if reset is None:
        z = np.zeros((0, 0))
        return start, 0, z, z, np.zeros(0), np.zeros(0)
    n = reset.n_states
    M = np.eye(n) - 0.5 * dt * reset.A_R
    T = np.linalg.inv(M)
    return start, n, T, M, 0.5 * dt * (T @ reset.B_R[:, 0]), reset.gamma.copy()


def _block_names(loop: ResetLoop) -> dict[str, str]:
    """The name of each block in messages: a DualLoop's ``C_pos`` is its ``tracking``."""
    pos = "tracking (c_pos)" if isinstance(loop, DualLoop) else "c_pos"
    return dict(plant="plant", c_pre="c_pre", shaping="shaping", c_par="c_par", c_pos=pos,
                damping="damping")


def _poles_zeros(sys: ct.LTI) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """The finite poles and zeros of a SISO model: the roots of a transfer function's
    denominator and numerator, or the eigenvalues of a state space and the finite ones of
    its Rosenbrock pencil, balanced first (a millisecond, against python-control's several)."""
    if isinstance(sys, ct.TransferFunction):
        num, den = (np.atleast_1d(np.asarray(c, dtype=float)) for c in (sys.num[0][0],
                                                                         sys.den[0][0]))
        return np.roots(den), np.roots(num)
    ss = _balanced(sys)
    n = ss.nstates
    if n == 0:
        return np.zeros(0, complex), np.zeros(0, complex)
    pencil = np.block([[ss.A, ss.B], [ss.C, ss.D]])
    mass = np.zeros_like(pencil)
    mass[:n, :n] = np.eye(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeros = eigvals(pencil, mass)
    return np.linalg.eigvals(ss.A), zeros[np.isfinite(zeros)]


#: Per thread, how many :func:`sampling_unchecked` blocks are open around the current code.
_UNCHECKED = threading.local()


@contextlib.contextmanager
def sampling_unchecked() -> Iterator[None]:
    """Discretise without the Nyquist check, in this thread only.

    Inside the block no discretisation of this thread warns
    (:class:`~resetlab.warnings.SamplingWarning`) or computes the blocks' poles and zeros for
    the check. For a search or a sweep over many candidate loops that measures their sampled
    behaviour: the warning says that the sampled loop is distorted, and the sampled loop is
    what such a study simulates, so one warning per candidate says nothing it needs. The
    switch is per thread, unlike ``warnings.catch_warnings``, which changes the process's
    filters and, entered by several threads of a sweep at once, can leave them changed.

    Yields
    ------
    None

    Examples
    --------
    A lead filter with its pole above the Nyquist frequency of 10 kHz sampling (5 kHz):

    >>> import warnings
    >>> import control as ct
    >>> import resetlab as rl
    >>> from resetlab.sim import sampling_unchecked
    >>> G = ct.tf([1e6], [1, 200, 1e6])
    >>> loop = rl.ResetLoop(G, None, c_pos=ct.tf([1 / 3000.0, 1.0], [1 / 40000.0, 1.0]))
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = rl.discretise(loop, 1e-4)
    ...     with sampling_unchecked():
    ...         _ = rl.discretise(loop, 1e-4)
    >>> [str(w.message).split(" (")[0] for w in caught]
    ['c_pos has a pole at 6366.2 Hz']
    """
    depth = getattr(_UNCHECKED, "depth", 0)
    _UNCHECKED.depth = depth + 1
    try:
        yield
    finally:
        _UNCHECKED.depth = depth


def _check_sampling(name: str, sys: ct.LTI | None, dt: float, stacklevel: int) -> None:
    """:class:`~resetlab.warnings.SamplingWarning` if the continuous block ``sys``, about to be
    discretised with Tustin, has a pole or a zero (a notch's frequency is its zeros') at or
    above the Nyquist frequency ``pi/dt``, naming the highest; nothing inside
    :func:`sampling_unchecked`."""
    if getattr(_UNCHECKED, "depth", 0):
        return
    if sys is None or isinstance(sys, ct.FrequencyResponseData):
        return  # no model: refused where it would be sampled
    poles, zeros = _poles_zeros(sys)
    roots = [("pole", abs(p)) for p in poles] + [("zero", abs(z)) for z in zeros]
    if not roots:
        return
    kind, w = max(roots, key=lambda kr: kr[1])
    nyquist = np.pi / dt
    if w >= nyquist * (1 - 1e-9):
        warnings.warn(
            f"{name} has a {kind} at {w / (2 * np.pi):.6g} Hz (|s| = {w:.6g} rad/s), at or "
            f"above the Nyquist frequency {nyquist / (2 * np.pi):.6g} Hz (pi/dt = "
            f"{nyquist:.6g} rad/s, dt = {dt!r} s): Tustin maps it to "
            f"{np.arctan(w * dt / 2) / (np.pi * dt):.6g} Hz, below Nyquist, so the sampled "
            f"{name} is distorted there; sample faster or keep the block below Nyquist",
            SamplingWarning, stacklevel=stacklevel)


def _check_blocks_sampling(loop: ResetLoop, dt: float) -> None:
    """:func:`_check_sampling` for every block that Tustin discretises (the reset flow too)."""
    names = _block_names(loop)
    for attr in ("c_pre", "shaping", "c_par", "c_pos", "damping"):
        _check_sampling(names[attr], getattr(loop, attr), dt, stacklevel=5)
    if loop.reset is not None:
        _check_sampling("reset (the reset element's flow)", loop.reset.base_linear, dt,
                        stacklevel=5)


def _refuse_measured(loop: ResetLoop) -> None:
    """TypeError naming the first block that is measured frequency-response data."""
    for attr, name in _block_names(loop).items():
        if isinstance(getattr(loop, attr), ct.FrequencyResponseData):
            raise TypeError(f"{name} is measured frequency-response data "
                            "(control.FrequencyResponseData), which has no realisation to "
                            "sample: the sampled loop needs a model of every block (a tf, ss "
                            "or zpk, or a number for a static gain); fit one to the data first")


def discretise(loop: ResetLoop, dt: float) -> DiscreteLoop:
    """Discretise a :class:`~resetlab.loop.ResetLoop` (DualLoop included) as the FPGA runs it.

    Parameters
    ----------
    loop : ResetLoop
        The continuous loop: any :class:`~resetlab.loop.ResetLoop`, the paper's
        :class:`~resetlab.loop.DualLoop` included.
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    DiscreteLoop
        Reusable by :func:`~resetlab.sim.run.simulate` and
        :func:`~resetlab.sim.run.simulate_many` at the same ``dt``: discretise once, simulate
        many times (a new object on every call).

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop, a block (the plant included) is measured
        frequency-response data (the message names it), or the plant is neither
        a python-control model nor a plant object with ``undelayed()`` and
        ``delay`` (the plant protocol of :mod:`resetlab.plant`).
    ValueError
        If ``dt`` is not > 0, the plant is not strictly proper, or its delay is
        shorter than ``dt/2``.

    Warns
    -----
    SamplingWarning
        If a block discretised with Tustin (``C_pre``, ``C_s``, ``C_par``, ``C_pos``,
        ``C_d``, the reset element's flow) has a pole or a zero at or above the Nyquist
        frequency ``pi/dt``: the message names the block, the frequency and Nyquist
        (:class:`resetlab.warnings.SamplingWarning`; the discretisation goes on,
        distorted there: module docstring).

    Notes
    -----
    Tustin for ``C_pre``, ``C_par``, ``C_pos`` (``C_t``), ``C_d``, ``C_s`` and the
    reset flow; exact ZOH and delay ``tau - dt/2`` for every plant given with a
    delay (ModalPlant, DelayedPlant), exact ZOH alone for a plain python-control
    plant (module docstring); a delay of more than :data:`STATE_DELAY_LIMIT` samples
    is held in the kernel's ring buffer. Discretising takes milliseconds (the matrix
    exponentials and Tustin transforms of every block), far more than a short
    simulation: pass the DiscreteLoop to the run functions. Given a continuous
    loop instead, they discretise it through a small cache keyed by the loop's
    class, ``dt`` and the *contents* of all its blocks (plant, reset element,
    ``C_pre``, ``C_par``, ``C_pos``, ``C_s``, ``C_d``; not the object's identity: a
    loop's attributes can be reassigned and python-control's arrays changed in
    place, which a key on ``id`` would miss), so the same loop is not discretised
    twice. The blocks known to the cache are python-control's ``TransferFunction``
    and ``StateSpace``, :class:`~resetlab.plant.ModalPlant`,
    :class:`~resetlab.plant.DelayedPlant` (around a ``TransferFunction`` or
    ``StateSpace``: a loop around it is found in the cache like any other) and
    :class:`~resetlab.reset.ResetElement`; a loop with a block of another type
    (e.g. a plant object of its own) is discretised on every call.

    Examples
    --------
    The toy loop of :class:`resetlab.loop.DualLoop` at 10 kHz: stable, and its
    base-linear open loop lags the continuous one by the hold's half sample,
    ``omega dt/2`` (0.57 deg at 200 rad/s):

    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> dl = rl.discretise(loop, 1e-4)
    >>> dl.matrices.n_states, bool(np.all(np.abs(dl.closed_loop_poles()) < 1))
    (5, True)
    >>> ratio = dl.base_linear_open_loop([200.0]) / loop.base_linear_open_loop([200.0])
    >>> np.abs(ratio).round(3).tolist(), np.rad2deg(np.angle(ratio)).round(2).tolist()
    ([1.0], [-0.57])

    The same loop with the reset element's feedthrough ``D_R`` moved into a parallel
    static path ``C_par`` and a first-order pre-filter (a :class:`~resetlab.loop.ResetLoop`):
    the pre-filter adds its state, the static path none, and the hold's lag is the same:

    >>> pre = ct.tf([1.0, 400.0], [1.0, 800.0])
    >>> gen = rl.ResetLoop(G, cg.reset_element.without_feedthrough(), c_pre=pre,
    ...                    c_par=cg.D_R, c_pos=cg.linear_part * rl.pi_controller(0.3, 600.0))
    >>> dg = rl.discretise(gen, 1e-4)
    >>> dg.matrices.n_states, dg.c_par.nstates
    (6, 0)
    >>> ratio = dg.base_linear_open_loop([200.0]) / gen.base_linear_open_loop([200.0])
    >>> np.abs(ratio).round(3).tolist(), np.rad2deg(np.angle(ratio)).round(2).tolist()
    ([1.0], [-0.57])
    """
    return _discretise(loop, dt, shared=False)


def _discretise(loop: ResetLoop, dt: float, shared: bool) -> DiscreteLoop:
    """:func:`discretise`; ``shared``: each block's discrete form taken from the block
    memory (:func:`_block`), for the run functions, which never hand the loop out."""
    if not isinstance(loop, ResetLoop):
        raise TypeError(f"loop must be a ResetLoop (DualLoop included); "
                        f"got {type(loop).__name__}")
    dt = positive_scalar(dt, "dt", unit="s")
    _refuse_measured(loop)
    _check_blocks_sampling(loop, dt)
    plant = _block("plant", loop.plant, dt, shared, lambda: _discrete_plant(loop.plant, dt))
    reset = loop.reset
    flow = None if reset is None else _tustin(reset.base_linear, dt, balance=False)
    blocks = {b: _block(b, getattr(loop, b), dt, shared,
                        lambda b=b: _tustin(getattr(loop, b), dt))
              for b in ("c_pre", "shaping", "c_par", "c_pos", "damping")}
    mats = _assemble(dt, plant, reset, flow, **blocks)
    return DiscreteLoop(dt, plant, blocks["c_pos"], blocks["damping"], reset, flow,
                        blocks["shaping"], mats, c_pre=blocks["c_pre"], c_par=blocks["c_par"])


# -- the discretisation cache of the run functions -----------------------------------------
_CACHE_SIZE = 32
_CACHE: OrderedDict = OrderedDict()
_CACHE_LOCK = threading.Lock()


_BLOCK_MEMORY_SIZE = 16
_BLOCK_MEMORY: OrderedDict = OrderedDict()


def _block(name: str, block: object, dt: float, shared: bool, make):
    """``make()``, the discrete form of one block, remembered by the block's contents and
    ``dt`` when ``shared``: the many loops of a design search or a sweep share their plant
    and damping, whose discretisation (the plant's matrix exponentials: most of the time of
    :func:`discretise`) is then done once. The same function of the same contents: the
    same numbers bit for bit."""
    key = None
    if shared and block is not None:
        prints = fingerprint(block)
        key = None if prints is None else (name, repr(float(dt)), prints)
    if key is None:
        return make()
    with _CACHE_LOCK:
        hit = _BLOCK_MEMORY.get(key)
        if hit is not None:
            _BLOCK_MEMORY.move_to_end(key)
            return hit
    value = make()
    with _CACHE_LOCK:
        _BLOCK_MEMORY[key] = value
        while len(_BLOCK_MEMORY) > _BLOCK_MEMORY_SIZE:
            _BLOCK_MEMORY.popitem(last=False)
    return value


def shared_discretisation(loop: ResetLoop, dt: float) -> DiscreteLoop:
    """:func:`discretise`, remembered for the last few loops by their contents (for the runs).

    The loops are keyed by their class and the contents of all their blocks (see
    :func:`discretise`, Notes), and their blocks' discrete forms shared between loops, so
    that the run functions and a batch of runs over many loops discretise each loop (and
    each plant) once. The object returned is shared: read it, never change or hand it out
    (:func:`discretise` makes a loop's own).

    Parameters
    ----------
    loop : ResetLoop
        The loop (a DualLoop included).
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    DiscreteLoop
        The same numbers as ``discretise(loop, dt)``, bit for bit.

    Raises
    ------
    TypeError, ValueError
        As :func:`discretise`.

    Warns
    -----
    SamplingWarning
        As :func:`discretise`, when the loop is discretised (not when it is remembered).
    """
    if not isinstance(loop, ResetLoop):
        return discretise(loop, dt)  # raises the TypeError
    parts = [fingerprint(getattr(loop, b)) for b in ("plant", "reset", "c_pre", "shaping",
                                                      "c_par", "c_pos", "damping")]
    if any(p is None for p in parts):
        return discretise(loop, dt)
    key = (type(loop), repr(float(dt)), tuple(parts))
    with _CACHE_LOCK:
        hit = _CACHE.get(key)
        if hit is not None:
            _CACHE.move_to_end(key)
            return hit
    dl = _discretise(loop, dt, shared=True)
    with _CACHE_LOCK:
        _CACHE[key] = dl
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return dl


def _empty_plant(dt: float) -> DiscretePlant:
    e = np.zeros(0)
    return DiscretePlant(dt, np.zeros((0, 0)), e, e, e, 0, 0.0)


def discretise_reset_element(reset: ResetElement, shaping: ct.LTI | None, dt: float
                             ) -> DiscreteLoop:
    """A reset element alone (and its shaping filter), sampled at ``dt``, as a loop.

    The loop has no plant: its input is ``e_r`` itself (for
    :func:`resetlab.simulate_reset_element`).

    Parameters
    ----------
    reset : ResetElement
        The element (its base-linear flow by Tustin, not balanced).
    shaping : control.LTI or None
        The shaping filter of the reset trigger (Tustin), or None.
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    DiscreteLoop
        With an empty plant, no ``C_pos``, no damping.

    Raises
    ------
    TypeError
        If ``reset`` is not a ResetElement or ``shaping`` not a python-control LTI (or is
        measured frequency-response data: it has no realisation).
    ValueError
        If ``dt`` is not > 0 or ``shaping`` is not SISO continuous-time.

    Warns
    -----
    SamplingWarning
        If the element's flow or ``shaping`` has a pole or a zero at or above ``pi/dt``
        (:func:`discretise`).
    """
    if not isinstance(reset, ResetElement):
        raise TypeError(f"reset must be a ResetElement; got {type(reset).__name__}")
    siso_lti(shaping, "shaping", allow_none=True)
    if isinstance(shaping, ct.FrequencyResponseData):
        raise TypeError("shaping is measured frequency-response data "
                        "(control.FrequencyResponseData), which has no realisation to sample; "
                        "fit a model to the data first")
    dt = positive_scalar(dt, "dt", unit="s")
    _check_sampling("reset (the reset element's flow)", reset.base_linear, dt, stacklevel=4)
    _check_sampling("shaping", shaping, dt, stacklevel=4)
    plant, flow, cs = _empty_plant(dt), _tustin(reset.base_linear, dt, False), _tustin(shaping, dt)
    return DiscreteLoop(dt, plant, None, None, reset, flow, cs,
                        _assemble(dt, plant, reset, flow, shaping=cs))
