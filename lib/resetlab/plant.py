"""Plant models: the collocated modal model, and any python-control model with a delay.

``G(s) = K e^{-s tau} (w_a/(s + w_a)) sum_i r_i w_i^2/(s^2 + 2 zeta_i w_i s + w_i^2)``
with positive residues ``r_i`` (collocated: poles and zeros interlace) and
``sum r_i = 1`` so that ``G(0) = K`` (:class:`ModalPlant`; a rigid-body mode,
``omega = 0``, adds a free-mass term ``K r/s^2`` instead). A model is stored as
JSON with its provenance (:func:`save_plant`, :func:`load_plant`); the paper
suite's calibrated P-621.1CD model is one (its ``load_stage()``).
:class:`DelayedPlant` wraps any python-control SISO model with a pure delay.
Measured frequency-response data can stand in for a model anywhere a plant is
taken by the analysis: :func:`resetlab.lti.frd_response` evaluates a
``control.FrequencyResponseData`` on any grid inside its measured range.

**The plant protocol.** What the library needs of a plant object (both classes
here follow it; any other object that does is taken too):

- ``plant(s)``: the exact response ``G(s)``, delay included, at an array of
  complex ``s`` (same shape out). :class:`~resetlab.loop.DualLoop` evaluates
  the plant with it (the HOSIDF analysis, margins, pseudo-sensitivity).
- ``plant.realisation(pade_order=12)``: a python-control ``StateSpace`` with
  the delay replaced by a Pade approximation; ``DualLoop`` checks closed-loop
  stability on it.
- ``plant.undelayed()``: a python-control ``StateSpace`` of ``G`` without its
  delay, strictly proper (``D = 0``) for simulation; and ``plant.delay``, the
  pure delay ``tau`` [s] >= 0. :func:`resetlab.sim.discretise` (and so
  :func:`resetlab.sim.simulate`) takes the zero-order hold of ``undelayed()``
  and applies the delay ``tau - dt/2`` (the hold itself delays by ``dt/2``), so
  ``tau >= dt/2`` is needed there.
- ``plant.dc_gain``: ``G(0)``, for what needs the static gain (the NRC gain
  ``gamma/|G(0)|`` of the paper's cases); it raises ``ValueError`` for a plant
  with a pole at 0 (a free mass), whose DC gain is infinite.

A plain python-control model (no ``delay``) is taken as it is by all of them:
the analysis evaluates it, and the sampled loop carries the hold's ``dt/2`` on
top of it, as a real sampled system would.
"""

from __future__ import annotations

import functools
import json
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._files import parse_json, read_user_text, write_text
from ._validate import (
    as_frequencies,
    count,
    describe,
    finite_scalar,
    positive_scalar,
    siso_lti,
)

__all__ = ["Mode", "ModalPlant", "DelayedPlant", "load_plant", "save_plant", "plant_from_json"]

#: Bounds of the numbers of plant data read by :meth:`ModalPlant.from_dict` (a plant file):
#: ``field -> (low, high, unit, why)`` for the magnitude of a non-zero value (``zeta`` only
#: against a huge integer here: :class:`Mode` bounds it to (0, 1), with its own message).
#: Beyond them no plant of a reset controller lies, and the arithmetic of the analysis (the
#: modes' ``omega^2``, the Pade approximation of the delay, products of gains) would leave
#: the doubles' range or their precision; a value outside is a slip, refused by field.
_DATA_BOUNDS = {
    "gain": (0.0, 1e15, "", "a static gain above 1e15 in any unit of output per volt"),
    "delay": (0.0, 1e3, "s", "a pure delay above 1000 s"),
    "omega_lag": (1e-6, 1e10, "rad/s", "a corner outside 1e-6 rad/s .. 1e10 rad/s (1.6 GHz)"),
    "omega": (1e-6, 1e10, "rad/s", "a mode outside 1e-6 rad/s .. 1e10 rad/s (1.6 GHz)"),
    "residue": (1e-15, 1e15, "", "a residue outside 1e-15 .. 1e15"),
    "zeta": (0.0, 1e15, "", "a damping ratio of that size: 0 < zeta < 1"),  # Mode: (0, 1)
}


def _short(x: float) -> str:
    """``1e15``, ``1e-6``, ``1000``: a bound as it is written in the docs."""
    return f"{x:g}".replace("e+", "e").replace("e-0", "e-").replace("e0", "e")


#: Most modes plant data may hold: a model of measured data has a handful (the calibrated
#: stage three); thousands would make every evaluation and realisation slow.
_MAX_MODES = 64


# -- the parts of a realisation, each made once per value ------------------------------------------
# A study of plant variants (the scorecard's robustness grid: 125 plants from 5 modal sums and
# 5 delays) or a search's evaluations realise the same parts again and again, and
# python-control's transfer-function sums and conversions are most of a realisation's cost.
# A part is the same computation on the same values whether made now or kept, so every
# realisation is the same bit for bit. The kept parts are never handed out: a realisation is
# a product of them, a new object.
@functools.lru_cache(maxsize=256)
def _modal_tf(modes: tuple[Mode, ...]) -> ct.TransferFunction:
    """The modal sum ``sum_i r_i w_i^2/(s^2 + 2 zeta_i w_i s + w_i^2)``."""
    return sum((m._tf() for m in modes), ct.tf([0.0], [1.0]))


@functools.lru_cache(maxsize=256)
def _modal_sum(modes: tuple[Mode, ...]) -> ct.StateSpace:
    """The modal sum (:func:`_modal_tf`) as a state space."""
    return ct.ss(_modal_tf(modes))


@functools.lru_cache(maxsize=256)
def _lag(omega_lag: float) -> ct.StateSpace:
    """The first-order lag ``w_a/(s + w_a)`` as a state space."""
    return ct.ss(ct.tf([omega_lag], [1.0, omega_lag]))


@functools.lru_cache(maxsize=256)
def _pade(delay: float, order: int) -> ct.StateSpace:
    """The Pade approximation of ``e^{-s delay}`` of ``order`` as a state space."""
    num, den = ct.pade(delay, order)
    return ct.ss(ct.tf(num, den))


@dataclass(frozen=True)
class Mode:
    """One structural mode: natural frequency [rad/s], damping ratio, residue (> 0).

    A flexible mode (``omega > 0``) contributes
    ``residue omega^2/(s^2 + 2 zeta omega s + omega^2)`` to the modal sum of
    :class:`ModalPlant`. A rigid-body mode (``omega = 0``, a free mass)
    contributes ``residue/s^2``: it has no damping ratio, so ``zeta`` must be 0
    (a non-zero ``zeta`` is refused rather than silently ignored), and its
    residue [rad^2/s^2] is not normalised (see :class:`ModalPlant`).

    Parameters
    ----------
    omega : float
        Natural frequency [rad/s], > 0; or 0 for a rigid-body mode.
    zeta : float
        Damping ratio [-], in (0, 1); exactly 0 for a rigid-body mode.
    residue : float
        Residue, > 0 (collocated): [-] for a flexible mode (:class:`ModalPlant`
        normalises the flexible residues to sum to 1), [rad^2/s^2] for a
        rigid-body mode.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If an argument is out of range.
    """

    omega: float
    zeta: float
    residue: float

    def __post_init__(self) -> None:
        w = finite_scalar(self.omega, "mode omega")
        if w < 0:
            raise ValueError(f"mode omega must be > 0 [rad/s], or 0 for a rigid-body mode; "
                             f"got {w!r}")
        z = finite_scalar(self.zeta, "mode zeta")
        if w == 0 and z != 0:
            raise ValueError(f"mode zeta must be 0 for a rigid-body mode (omega = 0: a free "
                             f"mass has no damping ratio); got {z!r}")
        if w > 0 and not 0 < z < 1:
            raise ValueError(f"mode zeta must be in (0, 1); got {z!r}")
        positive_scalar(self.residue, "mode residue (collocated: > 0)", unit="-")

    @property
    def rigid(self) -> bool:
        """True for a rigid-body mode (``omega = 0``: the term ``residue/s^2``)."""
        return self.omega == 0

    def _tf(self) -> ct.TransferFunction:
        """The mode's term of the modal sum as a transfer function."""
        if self.rigid:
            return ct.tf([self.residue], [1.0, 0.0, 0.0])
        return ct.tf([self.residue * self.omega**2], [1.0, 2 * self.zeta * self.omega,
                                                      self.omega**2])


class _DelayedResponse:
    """What both plant classes derive from ``__call__``, ``undelayed()`` and ``delay``."""

    def frequency_response(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``G(j omega)`` on a grid of angular frequencies.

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
        return self(1j * w)

    def realisation(self, pade_order: int = 12) -> ct.StateSpace:
        """State space with the delay replaced by its Pade approximation of ``pade_order``.

        Parameters
        ----------
        pade_order : int
            Order of the Pade approximation of ``e^{-s tau}``, >= 1.

        Returns
        -------
        control.StateSpace
            :meth:`undelayed` alone when ``delay == 0``.

        Raises
        ------
        ValueError
            If ``pade_order`` is not an integer >= 1.
        """
        order = count(pade_order, "pade_order")
        g = self.undelayed()
        if self.delay == 0:
            return g
        return ct.ss(_pade(self.delay, order) * g)


@dataclass(frozen=True)
class ModalPlant(_DelayedResponse):
    """Modal plant with first-order lag and pure delay (see module docstring).

    ``G(s) = K e^{-s tau} (w_a/(s + w_a)) sum_i r_i w_i^2/(s^2 + 2 zeta_i w_i s + w_i^2)``.

    A rigid-body mode (``Mode(0.0, 0.0, r)``) adds the free-mass term ``r/s^2``
    to the sum (scaled by ``K``, lagged and delayed like the rest). The residues
    of the flexible modes are normalised to sum to 1, so ``K`` stays their
    static gain; a rigid-body residue is kept as given. ``G(0)`` is then
    infinite: :attr:`dc_gain` raises, and so does anything that needs it (the
    paper's NRC gain ``gamma/|G(0)|``, the paper suite's ``paper_case``).

    Parameters
    ----------
    gain : float
        ``K`` (> 0) [plant output per volt]: the DC gain ``G(0)`` without a
        rigid-body mode.
    delay : float
        Pure delay ``tau`` [s], >= 0.
    omega_lag : float
        Corner of the first-order lag ``w_a`` [rad/s], > 0.
    modes : tuple of Mode
        The modes; the flexible modes' residues are normalised to sum to 1 and the
        modes sorted by frequency (rigid-body modes first).
    provenance : dict
        Free-form description of where the parameters come from.

    Raises
    ------
    TypeError
        If a number is not a real number.
    ValueError
        If ``gain`` or ``omega_lag`` is not > 0, ``delay < 0``, or ``modes`` is not a
        non-empty tuple of :class:`Mode`.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab import ModalPlant, Mode
    >>> G = ModalPlant(gain=2.0, delay=1e-4, omega_lag=1e4,
    ...                modes=(Mode(1000.0, 0.05, 3.0), Mode(3000.0, 0.05, 1.0)))
    >>> [m.residue for m in G.modes]
    [0.75, 0.25]
    >>> complex(G(0j)), G.interlaced()
    ((2+0j), True)
    >>> round(G.peak_frequency(500.0, 5000.0))  # the first mode [rad/s]
    996
    >>> G.realisation(pade_order=4).nstates  # lag, two modes and a 4th-order Pade
    9
    """

    gain: float
    delay: float
    omega_lag: float
    modes: tuple[Mode, ...]
    provenance: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        positive_scalar(self.gain, "gain", unit="-")
        d = finite_scalar(self.delay, "delay")
        if d < 0:
            raise ValueError(f"delay must be >= 0 [s]; got {d!r}")
        positive_scalar(self.omega_lag, "omega_lag")
        if not self.modes or not all(isinstance(m, Mode) for m in self.modes):
            raise ValueError("modes must be a non-empty tuple of Mode")
        total = sum(m.residue for m in self.modes if not m.rigid)
        object.__setattr__(self, "modes", tuple(
            m if m.rigid else Mode(m.omega, m.zeta, m.residue / total)
            for m in sorted(self.modes, key=lambda m: m.omega)))

    # -- frequency response ------------------------------------------------------------
    def __call__(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Exact ``G(s)`` (delay included) at complex ``s``.

        Parameters
        ----------
        s : array_like
            Complex frequencies [rad/s], e.g. ``1j * omega``.

        Returns
        -------
        ndarray of complex
            ``G(s)`` [plant output per volt], the shape of ``s``.
        """
        s = np.asarray(s, dtype=complex)
        modal = sum(m.residue * m.omega**2 / (s**2 + 2 * m.zeta * m.omega * s + m.omega**2)
                    if not m.rigid else m.residue / s**2 for m in self.modes)
        return self.gain * np.exp(-s * self.delay) * self.omega_lag / (s + self.omega_lag) * modal

    @property
    def has_rigid_body(self) -> bool:
        """True when a mode is a rigid-body mode (``omega = 0``): ``G(0)`` is infinite."""
        return any(m.rigid for m in self.modes)

    @property
    def dc_gain(self) -> float:
        """DC gain ``G(0) = K`` [plant output per volt].

        Raises ``ValueError`` for a plant with a rigid-body mode, whose ``G(0)`` is
        infinite (what needs it, such as the NRC gain ``gamma/|G(0)|``, cannot use it).
        """
        if self.has_rigid_body:
            raise ValueError("the plant has a rigid-body mode (omega = 0, a pole at s = 0): "
                             "its DC gain G(0) is infinite, so nothing that needs it (e.g. the "
                             "NRC gain gamma/|G(0)|, resetlab.lti.nrc_gain) can use this plant")
        return float(self.gain)

    # -- realisations --------------------------------------------------------------------
    def undelayed(self) -> ct.StateSpace:
        """State space of ``G`` without its delay (lag in series with the modal sum).

        Returns
        -------
        control.StateSpace
            ``2 n_modes + 1`` states.
        """
        return ct.ss(self.gain * _modal_sum(self.modes) * _lag(self.omega_lag))

    def zeros(self) -> NDArray[np.complex128]:
        """Zeros of the modal sum (anti-resonances) [rad/s]; they interlace with the poles.

        Returns
        -------
        ndarray of complex
            The zeros in the s-plane [rad/s].
        """
        return np.asarray(ct.zeros(_modal_tf(self.modes)))

    def interlaced(self) -> bool:
        """True when poles and zeros of the modal sum alternate (collocation, r_i > 0).

        Returns
        -------
        bool
        """
        poles = np.array([m.omega for m in self.modes])
        zeros = np.sort(np.unique(np.round(np.abs(self.zeros()), 6)))
        if zeros.size != poles.size - 1:
            return False
        return bool(np.all(poles[:-1] < zeros) and np.all(zeros < poles[1:]))

    def peak_frequency(self, omega_lo: float, omega_hi: float, n: int = 4000) -> float:
        """Frequency of the largest ``|G|`` in ``[omega_lo, omega_hi]`` [rad/s].

        Parameters
        ----------
        omega_lo, omega_hi : float
            Search interval [rad/s], > 0.
        n : int
            Log-spaced points searched.

        Returns
        -------
        float
            The grid point of the largest ``|G|`` [rad/s].

        Raises
        ------
        ValueError
            If a bound is not > 0.
        """
        w = np.geomspace(positive_scalar(omega_lo, "omega_lo"),
                         positive_scalar(omega_hi, "omega_hi"), n)
        return float(w[np.argmax(np.abs(self(1j * w)))])

    def with_parameters(self, **changes) -> "ModalPlant":
        """A copy with some fields replaced (``modes`` as a tuple of Mode).

        Parameters
        ----------
        **changes
            New values of ``gain``, ``delay``, ``omega_lag`` or ``modes``.

        Returns
        -------
        ModalPlant
            With the same provenance (copied).

        Raises
        ------
        ValueError
            As :class:`ModalPlant`, for an out-of-range value.
        """
        data = {f: getattr(self, f) for f in ("gain", "delay", "omega_lag", "modes")}
        data.update(changes)
        return ModalPlant(**data, provenance=dict(self.provenance))

    # -- persistence ---------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The plant as plain data (what :func:`save_plant` writes as JSON).

        Returns
        -------
        dict
            ``gain``, ``delay``, ``omega_lag``, ``modes`` (a list of dicts) and ``provenance``.
        """
        return {"gain": self.gain, "delay": self.delay, "omega_lag": self.omega_lag,
                "modes": [asdict(m) for m in self.modes], "provenance": self.provenance}

    @classmethod
    def from_dict(cls, data: dict) -> "ModalPlant":
        """Build a plant from the plain data of :meth:`to_dict`.

        Parameters
        ----------
        data : dict
            ``gain``, ``delay``, ``omega_lag``, ``modes`` and optionally ``provenance``.

        Returns
        -------
        ModalPlant

        Raises
        ------
        ValueError
            If a key is missing or a value is malformed or out of range: every number
            must be finite and within bounds no plant reaches (``gain`` and residues at
            most 1e15, ``delay`` at most 1000 s, ``omega_lag`` and a mode's ``omega`` in
            1e-6 .. 1e10 rad/s, or a mode's ``omega`` 0; a residue at least 1e-15), and
            ``modes`` holds at most 64 modes; the message names the field, the value and
            the bound.
        """
        if not isinstance(data, dict):
            raise ValueError(f"malformed plant data: must be a mapping; "
                             f"got {type(data).__name__}")
        missing = [k for k in ("gain", "delay", "omega_lag", "modes") if k not in data]
        if missing:
            raise ValueError(f"malformed plant data: lacks {missing} "
                             "(needs gain, delay, omega_lag, modes)")

        def number(key: str, value: object) -> float:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"malformed plant data: field {key!r} must be a number; "
                                 f"got {describe(value)}")
            if isinstance(value, float) and not np.isfinite(value):
                raise ValueError(f"malformed plant data: field {key!r} must be a finite "
                                 f"number; got {value!r}")
            bound = _DATA_BOUNDS[key.rsplit(".", 1)[-1]]
            if value != 0 and not bound[0] <= abs(value) <= bound[1]:
                low, high, unit, why = bound  # compared exactly, an int of any size too
                limit = f"at most {_short(high)}" if abs(value) > high else \
                    f"at least {_short(low)}"
                shown = describe(value) if isinstance(value, float) or abs(value) < 10**20 \
                    else f"an integer of {len(str(abs(value)))} digits"
                raise ValueError(f"malformed plant data: field {key!r} must be {limit}"
                                 f"{' ' + unit if unit else ''} in magnitude (no plant has "
                                 f"{why}); got {shown}")
            return float(value)

        modes = data["modes"]
        if not isinstance(modes, list) or not modes:
            raise ValueError(f"malformed plant data: field 'modes' must be a non-empty list; "
                             f"got {describe(modes)}")
        if len(modes) > _MAX_MODES:
            raise ValueError(f"malformed plant data: field 'modes' holds {len(modes)} modes; at "
                             f"most {_MAX_MODES} are read (a model of measured data has a "
                             f"handful)")
        parsed = []
        for i, m in enumerate(modes):
            if not isinstance(m, dict) or set(m) != {"omega", "zeta", "residue"}:
                raise ValueError(f"malformed plant data: field modes[{i}] must hold omega, "
                                 f"zeta and residue; got {m!r}")
            parsed.append(Mode(*(number(f"modes[{i}].{k}", m[k])
                                 for k in ("omega", "zeta", "residue"))))
        provenance = data.get("provenance", {})
        if not isinstance(provenance, dict):
            raise ValueError(f"malformed plant data: field 'provenance' must be a mapping; "
                             f"got {provenance!r}")
        return cls(number("gain", data["gain"]), number("delay", data["delay"]),
                   number("omega_lag", data["omega_lag"]), tuple(parsed), dict(provenance))


class DelayedPlant(_DelayedResponse):
    """A python-control SISO model with a pure delay: ``G(s) = P(s) e^{-s tau}``.

    Follows the plant protocol of the module docstring, like :class:`ModalPlant`,
    so any model (a transfer function, a state space, a zpk) with a delay can be
    analysed and simulated: :func:`resetlab.sim.discretise` takes the zero-order
    hold of ``P`` and applies ``tau - dt/2``, as for a ModalPlant.

    Parameters
    ----------
    system : control.TransferFunction or control.StateSpace
        ``P``: continuous-time, SISO, proper (strictly proper for simulation).
    delay : float
        Pure delay ``tau`` [s], finite and >= 0 (>= ``dt/2`` for simulation at ``dt``).

    Raises
    ------
    TypeError
        If ``system`` is not a python-control model (measured
        ``FrequencyResponseData`` included: it has no realisation), or ``delay``
        is not a real number.
    ValueError
        If ``system`` is not SISO, not continuous-time or not proper, or ``delay``
        is negative or not finite.

    Examples
    --------
    >>> import control as ct
    >>> import numpy as np
    >>> from resetlab import DelayedPlant
    >>> G = DelayedPlant(ct.tf([1.0], [2.0, 0.0, 0.0]), 5e-4)  # free mass 2 kg, 0.5 ms
    >>> g = G(np.array([100j]))
    >>> round(float(abs(g[0]) * 2e4), 12), round(float(np.angle(g[0])), 6)  # |2 s^2 G|, pi - 0.05
    (1.0, 3.091593)
    >>> G.realisation(pade_order=4).nstates  # two states and a 4th-order Pade
    6
    """

    __slots__ = ("_system", "_delay")

    def __init__(self, system: ct.LTI, delay: float) -> None:
        if isinstance(system, ct.FrequencyResponseData):
            raise TypeError("system must be a python-control model (tf, ss, zpk) with a "
                            "realisation; got FrequencyResponseData (measured data: pass it "
                            "to DualLoop as the plant directly)")
        siso_lti(system, "system")
        d = finite_scalar(delay, "delay")
        if d < 0:
            raise ValueError(f"delay must be >= 0 [s]; got {d!r}")
        self._system = system
        self._delay = d

    @property
    def system(self) -> ct.LTI:
        """The undelayed model ``P`` as given."""
        return self._system

    @property
    def delay(self) -> float:
        """The pure delay ``tau`` [s]."""
        return self._delay

    def __repr__(self) -> str:
        return f"DelayedPlant({describe(self._system)}, delay={self._delay!r})"

    def __call__(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Exact ``G(s) = P(s) e^{-s tau}`` at complex ``s``.

        Parameters
        ----------
        s : array_like
            Complex frequencies [rad/s], e.g. ``1j * omega``.

        Returns
        -------
        ndarray of complex
            ``G(s)``, the shape of ``s``.
        """
        s = np.asarray(s, dtype=complex)
        p = np.asarray(self._system(s.reshape(-1)), dtype=complex).reshape(s.shape)
        return p * np.exp(-s * self._delay)

    @property
    def dc_gain(self) -> float:
        """DC gain ``G(0) = P(0)``; raises ``ValueError`` for a pole at 0 (infinite gain)."""
        with np.errstate(divide="ignore", invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            g0 = np.asarray(ct.dcgain(self._system), dtype=complex).reshape(-1)[0]
        if not np.isfinite(g0):
            raise ValueError("the plant has a pole at s = 0 (an integrator or a free mass): its "
                             "DC gain G(0) is infinite, so nothing that needs it (e.g. the NRC "
                             "gain gamma/|G(0)|, resetlab.lti.nrc_gain) can use this plant")
        return float(np.real(g0))

    def undelayed(self) -> ct.StateSpace:
        """State space of ``P`` (the model without its delay).

        Returns
        -------
        control.StateSpace
            ``ct.ss(system)``.
        """
        return ct.ss(self._system)


def load_plant(path: Path | str) -> ModalPlant:
    """Read a :class:`ModalPlant` from the JSON file ``path`` (as written by :func:`save_plant`).

    Parameters
    ----------
    path : str or pathlib.Path
        The JSON file.

    Returns
    -------
    ModalPlant

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        Naming the path: the file is larger than 64 MiB, not UTF-8 (the byte's offset
        named), not valid JSON, nested more than 64 levels, or does not describe a plant
        (as :meth:`ModalPlant.from_dict`, the field named).
    """
    path = Path(path)
    return plant_from_json(read_user_text(path, "plant data"), str(path))


def plant_from_json(text: str, where: str = "plant data") -> ModalPlant:
    """Parse a :class:`ModalPlant` from JSON text; errors name ``where``.

    Parameters
    ----------
    text : str
        JSON of the form written by :func:`save_plant`.
    where : str
        Where the text comes from (e.g. a path), for error messages.

    Returns
    -------
    ModalPlant

    Raises
    ------
    ValueError
        Starting with ``where``: the text is not valid JSON, nests lists and objects more
        than 64 levels deep, or does not describe a plant (:meth:`ModalPlant.from_dict`).
    TypeError
        If ``text`` or ``where`` is not a string.
    """
    if not isinstance(text, str) or not isinstance(where, str):
        raise TypeError(f"text and where must be strings; got {type(text).__name__} and "
                        f"{type(where).__name__}")
    try:
        data = parse_json(text)
    except ValueError as exc:  # not JSON, or nested more than 64 levels
        raise ValueError(f"{where}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{where}: must hold a JSON object; got {type(data).__name__}")
    try:
        return ModalPlant.from_dict(data)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def save_plant(plant: ModalPlant, path: Path | str) -> Path:
    """Write ``plant`` as JSON to ``path`` (its folder is created).

    Parameters
    ----------
    plant : ModalPlant
        The plant.
    path : str or pathlib.Path
        The file to write (overwritten).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    TypeError
        If ``plant`` is not a ModalPlant.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from resetlab import ModalPlant, Mode, load_plant, save_plant
    >>> G = ModalPlant(1.0, 0.0, 1e4, (Mode(1000.0, 0.05, 1.0),))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     load_plant(save_plant(G, Path(tmp) / "stage.json")) == G
    True
    """
    if not isinstance(plant, ModalPlant):
        raise TypeError(f"plant must be a ModalPlant; got {type(plant).__name__}")
    return write_text(path, json.dumps(plant.to_dict(), indent=2) + "\n")
