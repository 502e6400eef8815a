"""Discrete-time hybrid simulation of the dual-loop reset control system (paper Fig. 2).

The closed loop is simulated as the paper's FPGA runs it, one sample of
``dt`` (30 us) at a time:

- measurement ``y_m = y + n`` (``n`` Gaussian noise, optional), error
  ``e = r - y_m``, trigger ``e_s = C_s e`` (``e_s = e`` without a shaping
  filter);
- reset element ``u_r = R(e)`` (``R = 1`` for a linear loop), tracking
  ``u_t = C_t u_r``, plant input ``u = u_t - C_d y_m + d`` (``d`` an input
  disturbance, optional), held constant over the sample (zero-order hold);
- the plant ``G`` from ``u`` to ``y``.

**Controllers.** ``C_t``, ``C_d``, ``C_s`` and the flow of the reset element
are discretised with Tustin by python-control (``sample_system(sys, dt,
'tustin')``, i.e. ``scipy.signal.cont2discrete`` 'bilinear'). ``C_t``, ``C_d``
and ``C_s`` are first given a diagonally balanced realisation, which changes
no transfer function: python-control realises a transfer function in
companion form, whose entries span more than 20 decades for the paper's
seventh-order ``C_t`` and ``C_s`` (Tustin on it is ill-conditioned,
reciprocal condition 1e-39). The plant's state space is balanced too before
its ZOH (on the companion form the ZOH model loses 7 digits).

**What the reset means in discrete time.** With ``M = I - (dt/2) A_R``,
Tustin gives ``A_d = M^-1 (I + (dt/2) A_R)``, ``B_d = dt M^-1 B_R``,
``C_d = C_R M^-1``, ``D_d = D_R + (dt/2) C_R M^-1 B_R``. Its state ``x_d`` is
not the continuous state ``x``: the trapezoidal estimate of ``x`` at sample
``k`` is ``x = M^-1 (x_d + (dt/2) B_R e) = M^-1 x_d + (B_d/2) e`` (then
``u_r = C_d x_d + D_d e = C_R x + D_R e`` exactly). A reset at sample ``k``
maps that estimate, ``x <- A_rho x``, and back, ``x_d = M x - (dt/2) B_R e``,
so that the reset means what it means in continuous time: for ``gamma = 0``
the output right after a reset is ``u_r = D_R e``. The reset is applied at
sample ``k`` when the sampled trigger changes sign (``e_s[k-1]`` and
``e_s[k]`` strictly opposite; an exact zero carries the previous sign, as in
:func:`resetlab.metrics.sign_changes`), and only where it changes the state
(``(A_rho - I) x != 0``, paper Eq. 2); only such samples are reset instants.

**Plant.** A plant with ``undelayed()`` and ``delay`` (a
:class:`~resetlab.plant.ModalPlant`) is discretised exactly: zero-order hold
of the undelayed state space (matrix exponential) and the delay split into
``m`` whole samples (a buffer) and a fraction ``theta`` (modified z-transform,
``x[k+1] = Phi x[k] + Gamma_a u[k-m-1] + Gamma_b u[k-m]`` with
``Gamma_b = int_0^{dt-theta} e^{A s} ds B`` and
``Gamma_a = e^{A (dt-theta)} int_0^theta e^{A s} ds B``, both from an augmented
matrix exponential). The zero-order hold itself delays by about ``dt/2``
relative to a continuous model, and the model's delay ``tau`` describes the
sampled system it was calibrated on, so the discrete plant applies
``tau - dt/2`` (a delay shorter than ``dt/2`` is refused). A python-control
plant is taken as it is (no delay, so its discrete loop carries the hold's
extra ``dt/2``); it must be strictly proper.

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

**Kernel.** The loop is assembled into one linear discrete system in the
state ``z = (x_p, u-buffer, x_s, x_r, x_t, x_d)``:
``z[k+1] = F z[k] + G w[k]`` with ``w = (r, n, d)`` and outputs
``(y, e, e_s, u_r, u) = H z + J w`` (:class:`ClosedLoopMatrices`); the only
nonlinearity is the reset of the ``x_r`` slice before the update. A numba
kernel runs it on plain float64 arrays, many runs in one call (``prange`` over
runs); one column sweep of ``[F; H F]`` per step yields the next state and its
outputs. On this project's machine it runs the Case 7 loop (28 states) at
about 6-7 million steps/s on one core, over 100 times python-control's
``input_output_response`` of the same equations (``make bench``). A run whose
largest state magnitude exceeds :data:`DIVERGENCE_BOUND` or is not finite
raises :class:`SimulationDivergedError`.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field

import control as ct
import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm, matrix_balance

from ._validate import (
    as_frequencies,
    describe,
    finite_scalar,
    harmonic_order,
    positive_scalar,
    siso_lti,
)
from .cases import SAMPLE_TIME
from .loop import DualLoop
from .metrics import fourier_coefficient
from .reset import ResetElement
from .units import rad_to_hz

__all__ = [
    "DIVERGENCE_BOUND",
    "OUTPUTS",
    "ClosedLoopMatrices",
    "DiscretePlant",
    "DiscreteLoop",
    "SimulationResult",
    "SimulationDivergedError",
    "discretise",
    "simulate",
    "simulate_many",
    "simulate_reset_element",
    "sine_reference",
    "triangle_reference",
    "harmonic",
    "resets_per_period",
]

#: A run stops and raises once any state magnitude exceeds this bound (or is not finite).
DIVERGENCE_BOUND = 1e12
#: Order of the output rows of :class:`ClosedLoopMatrices` (``H``, ``J``).
OUTPUTS = ("y", "e", "e_s", "u_r", "u")


class SimulationDivergedError(RuntimeError):
    """A simulated closed loop diverged (a state beyond the bound, or not finite).

    Attributes: ``run`` (index of the run), ``step`` (the sample whose update
    left the bound), ``time`` [s] and ``norm`` (largest state magnitude then).
    """

    def __init__(self, run: int, step: int, dt: float, norm: float, bound: float) -> None:
        self.run, self.step, self.time, self.norm = run, step, step * dt, norm
        what = "is not finite" if not np.isfinite(norm) else f"exceeds {bound:.3g}"
        super().__init__(
            f"the closed loop diverged in run {run} at step {step} (t = {step * dt:.6g} s): "
            f"max |state| = {norm:.6g} {what}; check the loop's stability "
            "(DiscreteLoop.closed_loop_poles) and the reference amplitude")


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
        return self.phi.shape[0]

    @property
    def n_buffer(self) -> int:
        """Length of the input buffer ``u[k-1], ..., u[k-m-1]`` (trimmed where unused)."""
        return self.delay_samples + int(np.any(self.gamma_a != 0))

    def frequency_response(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``G_d(e^{j omega dt}) = c (zI - phi)^-1 (gamma_a z^-(m+1) + gamma_b z^-m)``."""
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
    ``(y, e, e_s, u_r, u) = H z + J w`` (:data:`OUTPUTS`), the first three
    before and the last two after the reset at that sample. The reset element's
    discrete state is ``z[reset_start : reset_start + reset_states]``; its
    continuous estimate is ``x = to_continuous @ x_d + half_input * e`` and
    ``x_d = to_discrete @ (x - half_input * e)`` maps back; ``gamma`` is the
    diagonal of ``A_rho``.
    """

    F: NDArray[np.float64]
    G: NDArray[np.float64]
    H: NDArray[np.float64]
    J: NDArray[np.float64]
    reset_start: int
    reset_states: int
    to_continuous: NDArray[np.float64]
    to_discrete: NDArray[np.float64]
    half_input: NDArray[np.float64]
    gamma: NDArray[np.float64]

    @property
    def n_states(self) -> int:
        return self.F.shape[0]


@dataclass(frozen=True, eq=False)
class DiscreteLoop:
    """A :class:`~resetlab.loop.DualLoop` discretised at ``dt`` (see the module docstring).

    Build it with :func:`discretise`. ``tracking``, ``damping`` and
    ``shaping`` are the Tustin-discretised python-control systems,
    ``reset_flow`` the Tustin-discretised base-linear reset element (its
    states keep their meaning), ``reset`` the continuous element; None where
    the loop has no such block. ``matrices`` holds the assembled closed loop
    the kernel runs.
    """

    dt: float
    plant: DiscretePlant
    tracking: ct.StateSpace | None
    damping: ct.StateSpace | None
    reset: ResetElement | None
    reset_flow: ct.StateSpace | None
    shaping: ct.StateSpace | None
    matrices: ClosedLoopMatrices = field(repr=False)

    def base_linear_open_loop(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Discrete ``L_bl = R_bl C_t G/(1 + G C_d)`` at ``z = e^{j omega dt}`` [rad/s].

        The counterpart of :meth:`resetlab.loop.DualLoop.base_linear_open_loop`
        for the loop as simulated.
        """
        w = as_frequencies(omega)
        z = np.exp(1j * w * self.dt)
        g = self.plant.frequency_response(w)
        inner = g if self.damping is None else g / (1.0 + g * _response(self.damping, z))
        return _response(self.reset_flow, z) * _response(self.tracking, z) * inner

    def closed_loop_poles(self) -> NDArray[np.complex128]:
        """Poles of the base-linear discrete closed loop (eigenvalues of ``F``), z-plane."""
        return np.linalg.eigvals(self.matrices.F)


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
                        "or a plant object with undelayed() and delay (ModalPlant); "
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
def _assemble(dt: float, plant: DiscretePlant, shaping, reset: ResetElement | None,
              reset_flow, tracking, damping) -> ClosedLoopMatrices:
    """``F, G, H, J`` of the closed loop from the discrete blocks (layout in the docstring)."""
    blocks = [None, None, shaping, reset_flow, tracking, damping]
    sizes = [plant.n_states, plant.n_buffer] + [0 if b is None else b.nstates for b in blocks[2:]]
    off = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    nz = int(off[-1])
    sl = [slice(off[i], off[i + 1]) for i in range(6)]
    W = np.eye(3)  # rows: r, n, d

    def zrow(i, vec):
        row = np.zeros(nz)
        row[sl[i]] = vec
        return row

    def output(i, sys, inp):  # C x + D inp (identity for a missing block)
        if sys is None:
            return inp
        dd = float(sys.D[0, 0])
        return zrow(i, sys.C[0]) + dd * inp[0], dd * inp[1]

    y = (zrow(0, plant.c), np.zeros(3))
    ym = (y[0], W[1])
    e = (-y[0], W[0] - W[1])
    es, ur = output(2, shaping, e), output(3, reset_flow, e)
    ut = output(4, tracking, ur)
    ud = output(5, damping, ym) if damping is not None else (np.zeros(nz), np.zeros(3))
    u = (ut[0] - ud[0], ut[1] - ud[1] + W[2])
    F, G = np.zeros((nz, nz)), np.zeros((nz, 3))

    def drive(rows, vec, sig):  # rows += vec * sig
        F[rows] += np.outer(vec, sig[0])
        G[rows] += np.outer(vec, sig[1])

    _plant_rows(F, plant, sl[0], off[1], u, drive)
    for i, sys, inp in ((2, shaping, e), (3, reset_flow, e), (4, tracking, ur), (5, damping, ym)):
        if sys is not None and sys.nstates:
            F[sl[i], sl[i]] = sys.A
            drive(sl[i], sys.B[:, 0], inp)
    H = np.vstack([s[0] for s in (y, e, es, ur, u)])
    J = np.vstack([s[1] for s in (y, e, es, ur, u)])
    return ClosedLoopMatrices(F, G, H, J, *_reset_map(dt, reset, int(off[3])))


def _plant_rows(F, plant: DiscretePlant, rows: slice, q0: int, u, drive) -> None:
    """Plant and delay-buffer rows: ``x+ = phi x + gamma_a u[k-m-1] + gamma_b u[k-m]``."""
    m, nb = plant.delay_samples, plant.n_buffer
    F[rows, rows] = plant.phi
    if m == 0:
        drive(rows, plant.gamma_b, u)  # u[k] itself
    else:
        F[rows, q0 + m - 1] += plant.gamma_b  # buffer q[i] holds u[k-1-i]
    if nb > m:
        F[rows, q0 + m] += plant.gamma_a
    if nb:
        drive(slice(q0, q0 + 1), np.ones(1), u)
        for i in range(1, nb):
            F[q0 + i, q0 + i - 1] = 1.0


def _reset_map(dt: float, reset: ResetElement | None, start: int) -> tuple:
    """``reset_start, reset_states, M^-1, M, B_d/2, gamma`` with ``M = I - (dt/2) A_R``."""
    if reset is None:
        z = np.zeros((0, 0))
        return start, 0, z, z, np.zeros(0), np.zeros(0)
    n = reset.n_states
    M = np.eye(n) - 0.5 * dt * reset.A_R
    T = np.linalg.inv(M)
    return start, n, T, M, 0.5 * dt * (T @ reset.B_R[:, 0]), reset.gamma.copy()


def discretise(loop: DualLoop, dt: float = SAMPLE_TIME) -> DiscreteLoop:
    """Discretise a :class:`~resetlab.loop.DualLoop` at ``dt`` as the FPGA runs it.

    Parameters
    ----------
    loop : DualLoop
        The continuous loop.
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    DiscreteLoop
        Reusable by :func:`simulate` and :func:`simulate_many` at the same ``dt``.

    Notes
    -----
    Tustin for ``C_t``, ``C_d``, ``C_s`` and the reset flow; exact ZOH and
    delay ``tau - dt/2`` for the plant (module docstring).
    """
    if not isinstance(loop, DualLoop):
        raise TypeError(f"loop must be a DualLoop; got {type(loop).__name__}")
    dt = positive_scalar(dt, "dt", unit="s")
    plant = _discrete_plant(loop.plant, dt)
    reset = loop.reset
    flow = None if reset is None else _tustin(reset.base_linear, dt, balance=False)
    blocks = dict(tracking=_tustin(loop.tracking, dt), damping=_tustin(loop.damping, dt),
                  shaping=_tustin(loop.shaping, dt))
    mats = _assemble(dt, plant, blocks["shaping"], reset, flow, blocks["tracking"],
                     blocks["damping"])
    return DiscreteLoop(dt, plant, blocks["tracking"], blocks["damping"], reset, flow,
                        blocks["shaping"], mats)


def _empty_plant(dt: float) -> DiscretePlant:
    e = np.zeros(0)
    return DiscretePlant(dt, np.zeros((0, 0)), e, e, e, 0, 0.0)


# -- the kernel -----------------------------------------------------------------------------
@numba.njit(cache=True)
def _sweep(Fat, Ga, za, n, na, w0, w1, w2, zn):
    """``zn = Fat^T za[:n] + Ga w``, four columns per pass (vectorises over ``i``).

    Summing four products before adding them to ``zn[i]`` shortens the
    dependency chain through ``zn`` fourfold; the order is fixed, so runs are
    reproducible (and equal to a plain matrix product to rounding).
    """
    for i in range(na):
        zn[i] = Ga[i, 0] * w0 + Ga[i, 1] * w1 + Ga[i, 2] * w2
    n4 = n - n % 4
    for j in range(0, n4, 4):
        z0, z1, z2, z3 = za[j], za[j + 1], za[j + 2], za[j + 3]
        c0, c1, c2, c3 = Fat[j], Fat[j + 1], Fat[j + 2], Fat[j + 3]
        for i in range(na):
            zn[i] += (c0[i] * z0 + c1[i] * z1) + (c2[i] * z2 + c3[i] * z3)
    for j in range(n4, n):
        zj = za[j]
        col = Fat[j]
        for i in range(na):
            zn[i] += col[i] * zj


@numba.njit(cache=True)
def _run_one(Fat, Ga, J, Hr, n, r0, nr, T, M, h, gam, r, noise, dist, bound,
             y_out, e_out, es_out, ur_out, u_out, rst_out):
    """One run; returns (-1, 0) or (failing step, max |state|).

    ``za = (z, H z)``: one column sweep of ``Fat = [F; H F]^T`` per step gives
    the next state and its outputs before the reset; a reset corrects ``u_r``
    and ``u`` by the change of the reset states (rows ``Hr``).
    """
    na = n + 5
    za = np.zeros(na)
    zn = np.zeros(na)
    xc = np.zeros(nr)
    use_n = noise.shape[0] > 0
    use_d = dist.shape[0] > 0
    prev = 0.0
    for k in range(r.shape[0]):
        w0 = r[k]
        w1 = noise[k] if use_n else 0.0
        w2 = dist[k] if use_d else 0.0
        y = za[n] + J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2
        e = za[n + 1] + J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2
        es = za[n + 2] + J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2
        ur = za[n + 3] + J[3, 0] * w0 + J[3, 1] * w1 + J[3, 2] * w2
        u = za[n + 4] + J[4, 0] * w0 + J[4, 1] * w1 + J[4, 2] * w2
        if nr > 0:
            s = 1.0 if es > 0 else (-1.0 if es < 0 else prev)  # exact zero: carry the sign
            if s * prev < 0:
                changed = False
                for i in range(nr):  # continuous estimate x = M^-1 x_d + h e, then A_rho x
                    x = h[i] * e
                    for j in range(nr):
                        x += T[i, j] * za[r0 + j]
                    xc[i] = gam[i] * x - h[i] * e
                    changed = changed or gam[i] * x != x
                if changed:
                    for i in range(nr):  # x_d = M (A_rho x - h e)
                        xd = 0.0
                        for j in range(nr):
                            xd += M[i, j] * xc[j]
                        dx = xd - za[r0 + i]
                        za[r0 + i] = xd
                        ur += Hr[0, i] * dx
                        u += Hr[1, i] * dx
                    rst_out[k] = 1
            prev = s
        y_out[k] = y
        e_out[k] = e
        es_out[k] = es
        ur_out[k] = ur
        u_out[k] = u
        _sweep(Fat, Ga, za, n, na, w0, w1, w2, zn)
        big = 0.0
        total = 0.0
        for i in range(n):
            a = abs(zn[i])
            total += a
            big = max(big, a)
        if big > bound or not np.isfinite(total):
            return k, (big if np.isfinite(total) else np.inf)
        za, zn = zn, za
    return -1, 0.0


@numba.njit(cache=True, parallel=True)
def _kernel(Fat, Ga, J, Hr, nz, r0, nr, T, M, h, gam, run_loop, R, Nz, Dz, bound,
            Y, E, ES, UR, U, RST, fail_step, fail_norm):
    """All runs, ``prange`` over runs; loop ``run_loop[i]`` drives run ``i``."""
    empty = np.zeros(0)
    for i in numba.prange(R.shape[0]):
        li = run_loop[i]
        noise = Nz[i] if Nz.shape[0] > 0 else empty
        dist = Dz[i] if Dz.shape[0] > 0 else empty
        k, norm = _run_one(Fat[li], Ga[li], J[li], Hr[li], nz[li], r0[li], nr[li], T[li],
                           M[li], h[li], gam[li], R[i], noise, dist, bound,
                           Y[i], E[i], ES[i], UR[i], U[i], RST[i])
        fail_step[i] = k
        fail_norm[i] = norm


def _stack(mats: Sequence[ClosedLoopMatrices]) -> tuple:
    """Pad every loop's arrays to common sizes (zero padding is exact) for the kernel.

    Per loop: ``Fat = [F; H F]^T`` (column sweep), ``Ga = [G; H G]``, ``J``,
    ``Hr`` (the ``u_r`` and ``u`` rows of ``H`` on the reset states) and the reset map.
    """
    nzm = max(1, max(m.n_states for m in mats))
    nrm = max(1, max(m.reset_states for m in mats))
    L = len(mats)
    Fat, Ga = np.zeros((L, nzm, nzm + 5)), np.zeros((L, nzm + 5, 3))
    J, Hr = np.zeros((L, 5, 3)), np.zeros((L, 2, nrm))
    T, M = np.zeros((L, nrm, nrm)), np.zeros((L, nrm, nrm))
    h, gam = np.zeros((L, nrm)), np.zeros((L, nrm))
    ints = np.zeros((3, L), dtype=np.int64)
    for i, m in enumerate(mats):
        n, q, s = m.n_states, m.reset_states, m.reset_start
        Fat[i, :n, :n], Fat[i, :n, n:n + 5] = m.F.T, (m.H @ m.F).T
        Ga[i, :n], Ga[i, n:n + 5], J[i] = m.G, m.H @ m.G, m.J
        Hr[i, :, :q] = m.H[3:5, s:s + q]
        T[i, :q, :q], M[i, :q, :q], h[i, :q], gam[i, :q] = (m.to_continuous, m.to_discrete,
                                                            m.half_input, m.gamma)
        ints[:, i] = n, s, q
    return Fat, Ga, J, Hr, ints[0], ints[1], ints[2], T, M, h, gam


# -- results ----------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Sampled signals of one simulated run (arrays of one sample per step).

    Attributes
    ----------
    t : ndarray
        Sample times ``k dt`` [s].
    r, e, e_s, u, u_r, y : ndarray
        Reference, error ``r - y_m``, reset trigger, plant input, reset-element
        output (``e`` for a linear loop) and plant output (without noise).
    reset_indices : ndarray of int
        Samples where a reset changed the state.
    reset_times : ndarray
        ``t[reset_indices]`` [s].
    dt : float
        Sample time [s].
    has_reset : bool
        False for a linear loop (``reset=None``).
    """

    t: NDArray[np.float64]
    r: NDArray[np.float64]
    e: NDArray[np.float64]
    e_s: NDArray[np.float64]
    u: NDArray[np.float64]
    u_r: NDArray[np.float64]
    y: NDArray[np.float64]
    reset_indices: NDArray[np.intp]
    reset_times: NDArray[np.float64]
    dt: float
    has_reset: bool


def _reference(reference: ArrayLike, name: str, ndim: int) -> NDArray[np.float64]:
    try:
        arr = np.asarray(reference, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of real numbers; "
                        f"got {describe(reference)}") from exc
    if arr.ndim != ndim:
        shape = "1-D (samples)" if ndim == 1 else "2-D (runs, samples)"
        raise ValueError(f"{name} must be {shape}; got shape {arr.shape}")
    if arr.shape[-1] < 2 or arr.size == 0:
        raise ValueError(f"{name} must hold at least 2 samples per run; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.reshape(-1)))[0])
        raise ValueError(f"{name} must be finite; got {float(arr.reshape(-1)[bad])!r} at flat "
                         f"index {bad}")
    return np.array(arr, dtype=float, order="C", copy=True)  # the result holds it


def _discrete(loop: object, dt: float, name: str) -> DiscreteLoop:
    """``loop`` as a DiscreteLoop at ``dt`` (discretising a DualLoop, checking a DiscreteLoop)."""
    if isinstance(loop, DiscreteLoop):
        if not np.isclose(loop.dt, dt, rtol=1e-12, atol=0.0):
            raise ValueError(f"dt={dt!r} s does not match the discretisation of {name} "
                             f"(dt={loop.dt!r} s); pass dt={loop.dt!r} or discretise again")
        return loop
    if not isinstance(loop, DualLoop):
        raise TypeError(f"{name} must be a DualLoop or a DiscreteLoop; got {type(loop).__name__}")
    return discretise(loop, dt)


def _noise(noise_std: float, seed, shape: tuple) -> NDArray[np.float64]:
    std = finite_scalar(noise_std, "noise_std")
    if std < 0:
        raise ValueError(f"noise_std must be >= 0 [plant output units]; got {std!r}")
    if std == 0:
        return np.zeros((0, 0))
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral)):
        raise TypeError(f"seed must be None or an integer; got {describe(seed)}")
    return np.random.default_rng(seed).normal(0.0, std, size=shape)


def _disturbance(disturbance: ArrayLike | None, shape: tuple) -> NDArray[np.float64]:
    if disturbance is None:
        return np.zeros((0, 0))
    d = _reference(disturbance, "disturbance", np.ndim(disturbance))
    if d.ndim == 1 and d.shape[0] == shape[1]:
        d = np.tile(d, (shape[0], 1))  # a writable copy: one kernel signature for all calls
    if d.shape != shape:
        raise ValueError(f"disturbance must have the reference's shape {shape} (or one row of "
                         f"{shape[1]} samples); got shape {d.shape}")
    return d


def _run(loops: Sequence[DiscreteLoop], run_loop: NDArray, R: NDArray, dt: float,
         noise: NDArray, dist: NDArray) -> tuple[SimulationResult, ...]:
    """Run the kernel and wrap each run as a SimulationResult."""
    stacked = _stack([lp.matrices for lp in loops])
    runs, N = R.shape
    Y, E, ES, UR, U = (np.empty((runs, N)) for _ in range(5))
    RST = np.zeros((runs, N), dtype=np.int8)
    fail_step = np.full(runs, -1, dtype=np.int64)
    fail_norm = np.zeros(runs)
    _kernel(*stacked, run_loop.astype(np.int64), R, noise, dist, float(DIVERGENCE_BOUND),
            Y, E, ES, UR, U, RST, fail_step, fail_norm)
    bad = np.flatnonzero(fail_step >= 0)
    if bad.size:
        i = int(bad[0])
        raise SimulationDivergedError(i, int(fail_step[i]), dt, float(fail_norm[i]),
                                      DIVERGENCE_BOUND)
    t = np.arange(N) * dt
    for arr in (t, R, Y, E, ES, UR, U):
        arr.setflags(write=False)
    out = []
    for i in range(runs):
        idx = np.flatnonzero(RST[i])
        out.append(SimulationResult(t, R[i], E[i], ES[i], U[i], UR[i], Y[i], idx, t[idx], dt,
                                    loops[run_loop[i]].reset is not None))
    return tuple(out)


def simulate(loop: DualLoop | DiscreteLoop, reference: ArrayLike, dt: float = SAMPLE_TIME, *,
             noise_std: float = 0.0, disturbance: ArrayLike | None = None,
             seed: int | None = None) -> SimulationResult:
    """Simulate the sampled closed loop of paper Fig. 2 for one reference signal.

    Parameters
    ----------
    loop : DualLoop or DiscreteLoop
        The loop (discretised here), or one discretised by :func:`discretise`
        at this ``dt``.
    reference : array_like, 1-D
        Reference ``r[k]`` at ``t = k dt`` [plant output units], finite.
    dt : float
        Sample time [s], > 0.
    noise_std : float
        Standard deviation of Gaussian measurement noise on ``y`` (0: none).
    disturbance : array_like, optional
        Input disturbance ``d[k]`` added to ``u`` [plant input units], same length.
    seed : int, optional
        Seed of the noise: ``n = numpy.random.default_rng(seed).normal(0,
        noise_std, len(reference))``.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationDivergedError
        If a state exceeds :data:`DIVERGENCE_BOUND` or is not finite.
    """
    dt = positive_scalar(dt, "dt", unit="s")
    r = _reference(reference, "reference", 1)[None, :]
    dl = _discrete(loop, dt, "loop")
    return _run([dl], np.zeros(1, dtype=np.int64), r, dt, _noise(noise_std, seed, r.shape),
                _disturbance(disturbance, r.shape))[0]


def simulate_many(loops: DualLoop | DiscreteLoop | Sequence[DualLoop | DiscreteLoop],
                  references: ArrayLike, dt: float = SAMPLE_TIME, *, noise_std: float = 0.0,
                  disturbance: ArrayLike | None = None,
                  seed: int | None = None) -> tuple[SimulationResult, ...]:
    """Simulate many runs in one kernel call (runs in parallel over the cores).

    Parameters
    ----------
    loops : DualLoop, DiscreteLoop, or a sequence of them
        One loop for every run, or one loop per row of ``references``; each
        distinct loop object is discretised once.
    references : array_like, 2-D (runs, samples)
        One reference per row [plant output units], finite.
    dt, noise_std, seed
        As for :func:`simulate`; the noise of all runs is one draw
        ``default_rng(seed).normal(0, noise_std, references.shape)``.
    disturbance : array_like, optional
        Input disturbance: one row for all runs, or the shape of ``references``.

    Returns
    -------
    tuple of SimulationResult, one per row.
    """
    dt = positive_scalar(dt, "dt", unit="s")
    R = _reference(references, "references", 2)
    if isinstance(loops, DualLoop | DiscreteLoop):
        loops = [loops]
    elif not isinstance(loops, Sequence) or len(loops) not in (1, R.shape[0]):
        raise ValueError(f"loops must be one loop or a sequence of {R.shape[0]} loops (one per "
                         f"row of references); got {describe(loops)}")
    unique, index = {}, []
    for k, lp in enumerate(loops):
        key = id(lp)
        if key not in unique:
            unique[key] = (len(unique), _discrete(lp, dt, f"loops[{k}]"))
        index.append(unique[key][0])
    run_loop = np.asarray(index * R.shape[0] if len(loops) == 1 else index, dtype=np.int64)
    discrete = [d for _, d in sorted(unique.values(), key=lambda v: v[0])]
    return _run(discrete, run_loop, R, dt, _noise(noise_std, seed, R.shape),
                _disturbance(disturbance, R.shape))


def simulate_reset_element(reset: ResetElement, e_r: ArrayLike, dt: float = SAMPLE_TIME, *,
                           shaping: ct.LTI | None = None) -> SimulationResult:
    """Simulate a reset element alone, in open loop, with the closed-loop kernel.

    The input ``e_r`` drives the Tustin-discretised element; its trigger is
    ``C_s e_r`` (``e_r`` without ``shaping``); the reset logic is the one of
    :func:`simulate`. In the result ``e = e_r``, ``u = u_r`` and ``y = 0``.

    Parameters
    ----------
    reset : ResetElement
    e_r : array_like, 1-D
        Input samples at ``t = k dt``, finite.
    dt : float
        Sample time [s], > 0.
    shaping : control.LTI, optional
        Continuous shaping filter ``C_s(s)`` in the trigger path.
    """
    if not isinstance(reset, ResetElement):
        raise TypeError(f"reset must be a ResetElement; got {type(reset).__name__}")
    siso_lti(shaping, "shaping", allow_none=True)
    dt = positive_scalar(dt, "dt", unit="s")
    r = _reference(e_r, "e_r", 1)[None, :]
    plant, flow, cs = _empty_plant(dt), _tustin(reset.base_linear, dt, False), _tustin(shaping, dt)
    dl = DiscreteLoop(dt, plant, None, None, reset, flow, cs,
                      _assemble(dt, plant, cs, reset, flow, None, None))
    return _run([dl], np.zeros(1, dtype=np.int64), r, dt, np.zeros((0, 0)), np.zeros((0, 0)))[0]


# -- references and steady-state analysis -----------------------------------------------------
def _time(duration: float, dt: float) -> NDArray[np.float64]:
    duration = positive_scalar(duration, "duration", unit="s")
    dt = positive_scalar(dt, "dt", unit="s")
    n = int(round(duration / dt))
    if n < 2:
        raise ValueError(f"duration={duration!r} s holds fewer than 2 samples of dt={dt!r} s")
    return np.arange(n) * dt


def sine_reference(omega: float, amplitude: float, duration: float, dt: float = SAMPLE_TIME,
                   *, phase: float = 0.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``r = amplitude sin(omega t + phase)`` sampled at ``t = k dt``, ``k < duration/dt``.

    Parameters
    ----------
    omega : float
        Angular frequency [rad/s], > 0.
    amplitude : float
        Peak value [plant output units], finite.
    duration : float
        Length [s] (rounded to whole samples), > 0.
    dt : float
        Sample time [s], > 0.
    phase : float
        Phase [rad].

    Returns
    -------
    t, r : ndarray
    """
    w = positive_scalar(omega, "omega")
    a = finite_scalar(amplitude, "amplitude")
    p = finite_scalar(phase, "phase")
    t = _time(duration, dt)
    return t, a * np.sin(w * t + p)


def triangle_reference(omega: float, amplitude: float, duration: float, dt: float = SAMPLE_TIME
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Symmetric zero-mean triangle of peak ``amplitude`` and angular frequency ``omega``.

    In phase with ``sin(omega t)``: 0 at ``t = 0`` and rising, peak at a
    quarter period. Parameters as for :func:`sine_reference`.
    """
    f = rad_to_hz(positive_scalar(omega, "omega"))
    a = finite_scalar(amplitude, "amplitude")
    t = _time(duration, dt)
    p = np.mod(f * t + 0.25, 1.0)  # period fraction, shifted so that r(0) = 0
    return t, a * (1.0 - 4.0 * np.abs(p - 0.5))


def _steady_window(result: SimulationResult, omega: float, settle_periods: float
                   ) -> tuple[slice, int]:
    """Samples of the largest whole number of periods after ``settle_periods``."""
    if not isinstance(result, SimulationResult):
        raise TypeError(f"result must be a SimulationResult; got {type(result).__name__}")
    period = 1.0 / rad_to_hz(positive_scalar(omega, "omega"))
    settle = finite_scalar(settle_periods, "settle_periods")
    if settle < 0:
        raise ValueError(f"settle_periods must be >= 0; got {settle!r}")
    n = result.t.size
    k0 = int(np.ceil(settle * period / result.dt - 1e-9))
    periods = int(np.floor((n - k0) * result.dt / period + 1e-9))
    if periods < 1:
        raise ValueError(f"the run ({n * result.dt:.6g} s) holds no whole period of "
                         f"{period:.6g} s after settle_periods={settle!r}; simulate longer")
    return slice(k0, k0 + int(round(periods * period / result.dt))), periods


def harmonic(result: SimulationResult, omega: float, n: int = 1, signal: str = "e",
             settle_periods: float = 5) -> complex:
    """Steady-state ``n``-th harmonic ``c`` of a signal, ``x ~ |c| sin(n omega t + angle c)``.

    Computed by :func:`resetlab.metrics.fourier_coefficient` over the
    largest whole number of periods after ``settle_periods`` periods (rounded
    to whole samples). A simulated sensitivity is
    ``harmonic(res, w, signal='e') / harmonic(res, w, signal='r')``.

    Parameters
    ----------
    result : SimulationResult
    omega : float
        Fundamental angular frequency [rad/s], > 0.
    n : int
        Harmonic order, >= 1.
    signal : {'r', 'e', 'e_s', 'u', 'u_r', 'y'}
    settle_periods : float
        Periods skipped at the start, >= 0.
    """
    if signal not in ("r", "e", "e_s", "u", "u_r", "y"):
        raise ValueError(f"signal must be one of 'r', 'e', 'e_s', 'u', 'u_r', 'y'; "
                         f"got {describe(signal)}")
    n = harmonic_order(n)
    window, _ = _steady_window(result, omega, settle_periods)
    x = getattr(result, signal)[window]
    return fourier_coefficient(x, result.t[window], float(omega), n)


def resets_per_period(result: SimulationResult, omega: float, settle_periods: float = 5) -> float:
    """Mean number of resets per period of ``omega`` in steady state.

    Counts the reset instants in the largest whole number of periods after
    ``settle_periods`` periods. Two is the HOSIDF assumption; more is the
    multiple-reset behaviour of paper Fig. 5.

    Raises
    ------
    ValueError
        For the result of a linear loop (``reset=None``), which has no resets.
    """
    if isinstance(result, SimulationResult) and not result.has_reset:
        raise ValueError("result comes from a linear loop (reset=None): it has no reset "
                         "element, so reset statistics are undefined")
    window, periods = _steady_window(result, omega, settle_periods)
    idx = result.reset_indices
    return float(np.count_nonzero((idx >= window.start) & (idx < window.stop)) / periods)
