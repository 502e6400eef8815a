"""What the automatic design searches, and the controller each point of it is.

The searched parameters (:data:`SEARCH_SPACE`, in the paper's units): the CgLp (phase
lead ``phase_lead_deg`` at its design crossover ``f_c_hz``, the lead corner as a ratio
``f_l_ratio = f_l/f_c``, the reset factor ``gamma``; ``omega_f`` follows from
:func:`resetlab.design_cglp` without the shaping filter, as Table II was designed), the
shaping filter of Eq. (22)-(24) (``f_L_hz``, ``f_H_ratio = f_H/f_L``, ``lam``, ``Q``; the
second-order fit of the fractional part, as the paper; ``f_H`` at most
:data:`F_H_MAX_HZ`), and the first notch (``f_N1_hz``, ``Q_11``, ``Q_12``, within
:func:`resetlab.paper.tuning.tune_case`'s box around Table V). Table IV's ``phi_l`` is the
CgLp's phase lead, not a parameter of the filter; ``k_p`` is not searched but set by the
search's gain rule (:mod:`resetlab.paper.autodesign`).

A point of the space is a controller (:func:`design_spec`): Case 7's file
(:func:`resetlab.paper.paper_spec`) with the searched CgLp (by phase lead), shaping filter
and first notch, and its loop is that controller's ``loop`` (:func:`design_loop`,
:func:`build_loop`): the search builds no loop of its own.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import replace
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from .._validate import describe, positive_scalar
from ..cglp import CgLp
from ..loop import DualLoop
from ..units import deg_to_rad, hz_to_rad, rad_to_hz
from .cases import PHASE_LEAD_DEG, case_cglp, paper_spec
from .spec import CgLpPhaseLead, ControllerSpec, PaperShaping, SpecError, TrackingBlock
from .stage import load_stage

__all__ = [
    "F_H_MAX_HZ",
    "SEARCH_SPACE",
    "OPTIONAL_SPACE",
    "PARAMETER_NAMES",
    "NOTCH_1_PARAMETERS",
    "Infeasible",
    "check_parameters",
    "case7_parameters",
    "design_loop",
    "plant_or_stage",
    "build_loop",
    "design_spec",
]

#: Highest upper corner of the shaping filter [Hz]: half the 16.7 kHz Nyquist frequency of
#: the 30 us controller, so that Tustin keeps the filter's shape.
F_H_MAX_HZ = 8000.0

#: The searched parameters: name -> (low, high, scale), in the paper's units. ``f_l_ratio``
#: is ``f_l/f_c`` (Table II's omega_l over the CgLp's design crossover; Case 7: 0.55),
#: ``f_H_ratio`` is ``f_H/f_L`` (Table IV; Case 7: 4). The notch box is tune_case's: Table
#: V's value /1.1..*1.1 (frequency) and /1.3..*1.3 (Q factors).
SEARCH_SPACE: dict[str, tuple[float, float, str]] = {
    "phase_lead_deg": (5.0, 40.0, "lin"),
    "f_c_hz": (250.0, 500.0, "log"),
    "f_l_ratio": (0.15, 1.0, "log"),
    "gamma": (-0.5, 0.5, "lin"),
    "f_L_hz": (50.0, 1000.0, "log"),
    "f_H_ratio": (1.5, 20.0, "log"),
    "lam": (-2.0, 0.5, "lin"),
    "Q": (0.5, 3.0, "log"),
    "f_N1_hz": (1000.0 / 1.1, 1000.0 * 1.1, "log"),
    "Q_11": (1.0571 / 1.3, 1.0571 * 1.3, "log"),
    "Q_12": (0.7 / 1.3, 0.7 * 1.3, "log"),
}
#: Parameters a search may add to :data:`SEARCH_SPACE` (the multi-objective design of
#: :mod:`resetlab.paper.pareto` does; the single-objective one of Case 8 does not): the
#: tracking controller's integrator corner ``f_i_hz`` [Hz]. Absent, it is Case 7's (Table V:
#: 15 Hz).
OPTIONAL_SPACE: dict[str, tuple[float, float, str]] = {"f_i_hz": (8.0, 40.0, "log")}
#: The searched parameters' names, in the search vector's order.
PARAMETER_NAMES: tuple[str, ...] = tuple(SEARCH_SPACE)
#: The first notch's parameters (the freedom of the paper's tuning).
NOTCH_1_PARAMETERS: tuple[str, ...] = ("f_N1_hz", "Q_11", "Q_12")


class Infeasible(Exception):
    """A design that cannot be built; ``reason`` says which block.

    ``"cglp"``: a phase lead no CgLp reaches; ``"shaping"``: a shaping filter above
    :data:`F_H_MAX_HZ` or unstable.

    Parameters
    ----------
    reason : str
        ``"cglp"`` or ``"shaping"``.
    detail : str
        The message.
    """

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason


def check_parameters(parameters: object) -> dict[str, float]:
    """The searched parameters, checked: the names of the search spaces, finite numbers.

    Every name of :data:`SEARCH_SPACE` is needed; those of :data:`OPTIONAL_SPACE` may be given.

    Parameters
    ----------
    parameters : Mapping
        ``name -> value``.

    Returns
    -------
    dict
        ``name -> float``, in :data:`PARAMETER_NAMES`' order, then the optional ones given.

    Raises
    ------
    TypeError
        If ``parameters`` is not a mapping.
    ValueError
        If a name is missing or unknown, or a value is not finite or out of its range
        (frequencies, ratios and Q factors > 0, ``f_H_ratio`` > 1, ``gamma`` in (-1, 1]).
    """
    if not isinstance(parameters, Mapping):
        raise TypeError(f"parameters must be a dict with the keys of SEARCH_SPACE; got "
                        f"{describe(parameters)}")
    missing = [n for n in PARAMETER_NAMES if n not in parameters]
    extra = [n for n in parameters if n not in SEARCH_SPACE and n not in OPTIONAL_SPACE]
    if missing or extra:
        raise ValueError(f"parameters must have exactly the keys of SEARCH_SPACE (and any of "
                         f"OPTIONAL_SPACE); missing {missing}, unknown {extra}")
    out = {}
    for n in (*PARAMETER_NAMES, *(n for n in OPTIONAL_SPACE if n in parameters)):
        v = parameters[n]
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ValueError(f"parameters[{n!r}] must be a finite real number; got "
                             f"{describe(v)}")
        out[n] = float(v)
    for n in ("f_c_hz", "f_l_ratio", "f_L_hz", "Q", "f_N1_hz", "Q_11", "Q_12", "f_i_hz"):
        if n in out and out[n] <= 0:
            raise ValueError(f"parameters[{n!r}] must be > 0; got {out[n]!r}")
    if out["f_H_ratio"] <= 1.0:
        raise ValueError(f"parameters['f_H_ratio'] (f_H/f_L) must be > 1; got "
                         f"{out['f_H_ratio']!r}")
    if not -1.0 < out["gamma"] <= 1.0:
        raise ValueError(f"parameters['gamma'] must be in (-1, 1]; got {out['gamma']!r}")
    return out


def _design_crossover(cg: CgLp, phase_lead: float) -> float:
    """The lowest frequency in 100-1000 Hz where the CgLp's first-harmonic phase is
    ``phase_lead`` [rad/s] (the cglp_hosidf notebook's design crossover of Table II)."""
    w = hz_to_rad(np.geomspace(100.0, 1000.0, 400))
    ph = np.angle(cg.hosidf(w, 1)) - phase_lead
    k = int(np.flatnonzero(np.sign(ph[:-1]) != np.sign(ph[1:]))[0])
    return float(brentq(lambda x: np.angle(cg.hosidf(np.array([x]), 1)[0]) - phase_lead,
                        w[k], w[k + 1], xtol=1e-13 * w[k], rtol=1e-15))


def case7_parameters() -> dict[str, float]:
    """Case 7 in the searched parameters (:data:`SEARCH_SPACE`): Tables II, IV and V.

    The design crossover ``f_c_hz`` is where Table II's 20 deg CgLp has 20 deg of phase
    (329.6 Hz, on the rising side), so that :func:`build_loop` gives back Table II's
    omega_f (882.7832 Hz) from ``phase_lead_deg``, ``f_c_hz`` and ``f_l_ratio``.

    Returns
    -------
    dict
        ``name -> value`` for every key of :data:`SEARCH_SPACE`.

    Examples
    --------
    >>> from resetlab.paper.design_space import case7_parameters
    >>> p = case7_parameters()
    >>> p["phase_lead_deg"], round(p["f_c_hz"], 1), p["lam"], p["f_N1_hz"]
    (20.0, 329.6, -0.9, 1000.0)
    """
    spec, lead = _case7(), PHASE_LEAD_DEG[7]
    f_c = float(rad_to_hz(_design_crossover(case_cglp(7), deg_to_rad(lead))))
    s, n1 = spec.shaping, spec.tracking.notches[0]
    return {"phase_lead_deg": float(lead), "f_c_hz": f_c,
            "f_l_ratio": spec.reset.f_l_hz / f_c, "gamma": spec.reset.gamma, "f_L_hz": s.f_L_hz,
            "f_H_ratio": s.f_H_hz / s.f_L_hz, "lam": s.lam, "Q": s.Q, "f_N1_hz": n1.f_hz,
            "Q_11": n1.q_num, "Q_12": n1.q_den}


@lru_cache(maxsize=1)
def _case7() -> ControllerSpec:
    """The paper's Case 7 (its file), which a design keeps but for its searched blocks."""
    return paper_spec(7)


def _tracking(p: dict[str, float], k_p: float) -> TrackingBlock:
    """Case 7's tracking controller with the gain, first notch (and integrator corner, where
    given) of ``p``."""
    t = replace(_case7().tracking, k_p=float(k_p))
    if "f_i_hz" in p:
        t = replace(t, f_i_hz=p["f_i_hz"])
    return t.with_notch(0, f_hz=p["f_N1_hz"], q_num=p["Q_11"], q_den=p["Q_12"])


def _blocks(p: dict[str, float]) -> tuple[CgLpPhaseLead, PaperShaping]:
    """The CgLp and shaping blocks of ``p``; :class:`Infeasible` if one cannot be built."""
    try:
        reset = CgLpPhaseLead(p["phase_lead_deg"], p["f_c_hz"], p["f_l_ratio"] * p["f_c_hz"],
                              p["gamma"])
    except SpecError as exc:
        raise Infeasible("cglp", str(exc)) from None
    f_l, f_h = p["f_L_hz"], p["f_L_hz"] * p["f_H_ratio"]
    if f_h > F_H_MAX_HZ * (1 + 1e-12):
        raise Infeasible("shaping", f"f_H = {f_h:.1f} Hz is above {F_H_MAX_HZ:g} Hz")
    return reset, PaperShaping(f_l, f_h, p["lam"], p["Q"], 2)


def _design(p: dict[str, float], k_p: float, name: str = "design",
            description: str = "") -> ControllerSpec:
    """The controller of ``p`` at gain ``k_p``: Case 7's file with the searched blocks."""
    reset, shaping = _blocks(p)
    return replace(_case7(), name=name, description=description, tracking=_tracking(p, k_p),
                   reset=reset, shaping=shaping)


def design_loop(plant, p: dict[str, float], k_p: float) -> DualLoop:
    """The loop of checked parameters ``p`` at gain ``k_p``, unchecked for stability.

    Its controller's ``loop`` (:func:`design_spec`; the CgLp and the shaping fit are
    remembered across gains, so a gain search rebuilds neither).

    Parameters
    ----------
    plant : plant object or control.LTI
        The plant.
    p : dict
        Parameters as :func:`check_parameters` returns them.
    k_p : float
        The tracking gain [-], > 0.

    Returns
    -------
    DualLoop

    Raises
    ------
    Infeasible
        If the CgLp or the shaping filter cannot be built, or the shaping filter is unstable.
    """
    loop = _design(p, k_p).loop(plant, check_stability=False)
    if np.any(np.real(loop.shaping.poles()) >= 0):
        raise Infeasible("shaping", "the shaping filter has a pole in the right half-plane")
    return loop


def plant_or_stage(plant: object) -> object:
    """``plant``, or the calibrated stage for None.

    Parameters
    ----------
    plant : plant object, control.LTI or None
        The plant.

    Returns
    -------
    plant object or control.LTI

    Raises
    ------
    TypeError
        If ``plant`` is not callable (no plant).
    """
    if plant is None:
        return load_stage()
    if not callable(plant):
        raise TypeError(f"plant must be a plant object or a python-control LTI; got "
                        f"{describe(plant)}")
    return plant


def build_loop(parameters: Mapping[str, float], k_p: float, plant=None,
               check_stability: bool = True) -> DualLoop:
    """The dual loop of a design: Case 7 with the CgLp, shaping filter and notch of ``parameters``.

    Parameters
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units), e.g.
        :func:`case7_parameters`.
    k_p : float
        Tracking gain [-], > 0.
    plant : optional
        The plant; default the calibrated stage (:func:`resetlab.paper.load_stage`).
    check_stability : bool
        Raise :class:`~resetlab.loop.UnstableLoopError` if the base-linear loop is unstable.

    Returns
    -------
    DualLoop

    Raises
    ------
    TypeError, ValueError
        If ``parameters`` is not a dict with every key of :data:`SEARCH_SPACE` (finite,
        positive where a frequency, ratio or Q), ``k_p`` is not > 0, the CgLp's phase
        lead cannot be reached at ``f_c_hz``, or the shaping filter is unstable or its
        ``f_H`` above :data:`F_H_MAX_HZ`.

    Examples
    --------
    Case 7 rebuilt from its parameters:

    >>> import numpy as np
    >>> from resetlab.paper import paper_case
    >>> from resetlab.paper.design_space import build_loop, case7_parameters
    >>> w = np.geomspace(1e2, 3e4, 2000)
    >>> a = build_loop(case7_parameters(), 1.2129).open_loop(w)
    >>> bool(np.allclose(a, paper_case(7).open_loop(w), rtol=1e-9))
    True
    """
    p = check_parameters(parameters)
    k = positive_scalar(k_p, "k_p", unit="1")
    plant = plant_or_stage(plant)
    try:
        loop = design_loop(plant, p, k)
    except Infeasible as exc:
        raise ValueError(f"parameters {p!r}: {exc}") from None
    if check_stability:
        loop.check_stable()
    return loop


def design_spec(parameters: Mapping[str, float], k_p: float, name: str,
                description: str = ""):
    """A design as a controller file's contents (:mod:`resetlab.paper.spec`).

    How the search vector maps onto a controller: Case 7's file
    (:func:`resetlab.paper.paper_spec`) with the CgLp by phase lead (``phase_lead_deg`` at
    ``f_c_hz``, ``f_l_hz = f_l_ratio f_c_hz``, ``gamma``), the paper's shaping filter
    (``f_H_hz = f_H_ratio f_L_hz``, second-order fit), and ``k_p`` and the first notch of
    ``parameters`` in its tracking controller (and its integrator corner ``f_i_hz`` where
    given, :data:`OPTIONAL_SPACE`); its NRC, second notch and low-pass (and integrator,
    without ``f_i_hz``) are Case 7's. Every loop of the search is such a controller's ``loop``.

    Parameters
    ----------
    parameters : dict
        The searched parameters (:data:`SEARCH_SPACE` names, paper units).
    k_p : float
        Tracking gain [-], > 0.
    name : str
        The controller's name.
    description : str
        Its description.

    Returns
    -------
    resetlab.paper.spec.ControllerSpec

    Raises
    ------
    TypeError, ValueError
        As :func:`build_loop`.
    """
    p = check_parameters(parameters)
    k = positive_scalar(k_p, "k_p", unit="1")
    try:
        return _design(p, k, name, description)
    except Infeasible as exc:
        raise ValueError(f"parameters {p!r}: {exc}") from None
