"""The paper's seven cases as data: Tables II, IV and V (inputs), III and VI (targets).

Values are transcribed as printed (Hz, deg, dimensionless) with unit-suffixed
names; conversion to rad/s happens when the blocks are built
(:func:`tracking_controller`, :func:`case_cglp`, :func:`case_shaping`,
:func:`paper_case`). Tables III and VI are the published results the
calibration and the tuning aim at; the tests hold every transcription here
against ``expected/``. Case 1 is the linear baseline; Cases 2-5
add a CgLp with 5, 10, 15, 20 deg phase lead (Table II); Cases 6 and 7 are
Cases 4 and 5 with the shaping filter of Table IV.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import control as ct
import numpy as np

from ..cglp import CgLp
from ..loop import DualLoop
from ..lti import evaluate, lowpass, notch, nrc, nrc_gain, pi_controller, shaping_filter
from ..units import hz_to_rad
from .results import result
from .stage import load_stage

__all__ = [
    "CgLpSpec",
    "ShapingSpec",
    "TrackingSpec",
    "CaseSpec",
    "CGLP_TABLE",
    "SHAPING_TABLE",
    "TRACKING_TABLE",
    "CASES",
    "TABLE_III",
    "TABLE_VI",
    "NRC_GAMMA",
    "NRC_N",
    "F_FIRST_RESONANCE_HZ",
    "SAMPLE_TIME",
    "case_spec",
    "tracking_controller",
    "case_cglp",
    "case_shaping",
    "case_loop_blocks",
    "paper_case",
    "tracking_rows",
]

#: NRC tuning of the paper (Sec. III-C and IV-A): gamma = 1, n = 8, omega_n = 710 Hz.
NRC_GAMMA = 1.0
NRC_N = 8.0
F_FIRST_RESONANCE_HZ = 710.0
#: FPGA sampling time [s] (Sec. II).
SAMPLE_TIME = 30e-6
#: CgLp reset factor gamma_r of every CgLp case (Sec. IV-A).
CGLP_GAMMA = 0.0


@dataclass(frozen=True)
class CgLpSpec:
    """One column of Table II.

    Attributes
    ----------
    phi_l_deg : float
        The CgLp's phase lead at the crossover [deg].
    f_l_hz : float
        Corner of the lead filter ``omega_l`` [Hz].
    f_r_hz : float
        Corner of the reset lag ``omega_r`` [Hz].
    f_f_hz : float
        Upper corner of the lead filter ``omega_f`` [Hz].
    """

    phi_l_deg: float
    f_l_hz: float
    f_r_hz: float
    f_f_hz: float


@dataclass(frozen=True)
class ShapingSpec:
    """One row of Table IV.

    Attributes
    ----------
    phi_l_deg : float
        Phase lead of the case's CgLp [deg].
    f_L_hz, f_H_hz : float
        Lower and upper corners of the shaping filter ``omega_L``, ``omega_H`` [Hz].
    lam : float
        Order ``lambda`` of its fractional lead-lag [-].
    Q : float
        Quality factor of its second-order part [-].
    """

    phi_l_deg: float
    f_L_hz: float
    f_H_hz: float
    lam: float
    Q: float


@dataclass(frozen=True)
class TrackingSpec:
    """One column of Table V (tracking controller C_t, Eq. 14-15).

    Attributes
    ----------
    k_p : float
        Gain [-].
    f_i_hz : float
        Integrator corner ``omega_i`` [Hz].
    f_N1_hz : float
        Frequency of the first notch ``N_1`` [Hz].
    Q_11, Q_12 : float
        Quality factors of the zeros and of the poles of ``N_1`` [-].
    f_N2_hz : float
        Frequency of the second notch ``N_2`` [Hz].
    Q_21, Q_22 : float
        Quality factors of the zeros and of the poles of ``N_2`` [-].
    f_lpf_hz : float
        Corner of the first-order low-pass filter ``omega_lpf`` [Hz].
    """

    k_p: float
    f_i_hz: float
    f_N1_hz: float
    Q_11: float
    Q_12: float
    f_N2_hz: float
    Q_21: float
    Q_22: float
    f_lpf_hz: float


@dataclass(frozen=True)
class CaseSpec:
    """A case of the paper: its tracking controller, CgLp and shaping filter.

    Attributes
    ----------
    number : int
        The case number, 1-7.
    phi_l_deg : float or None
        The CgLp's phase lead [deg]; None for the linear Case 1.
    tracking : TrackingSpec
        The tracking controller (Table V).
    cglp : CgLpSpec or None
        The CgLp (Table II); None for Case 1.
    shaping : ShapingSpec or None
        The shaping filter (Table IV); None but for Cases 6 and 7.
    """

    number: int
    phi_l_deg: float | None
    tracking: TrackingSpec
    cglp: CgLpSpec | None
    shaping: ShapingSpec | None


#: Table II: CgLp corners by phase lead [deg].
CGLP_TABLE: dict[int, CgLpSpec] = {
    5: CgLpSpec(5, 261.6517, 161.6139, 405.6638),
    10: CgLpSpec(10, 219.3114, 135.4616, 486.4864),
    15: CgLpSpec(15, 205.5480, 126.9604, 672.3213),
    20: CgLpSpec(20, 181.2853, 111.9741, 882.7832),
}

#: Table IV: shaping filters of Cases 6 and 7.
SHAPING_TABLE: dict[int, ShapingSpec] = {
    6: ShapingSpec(15, 200.0, 800.0, -0.4, 1.3),
    7: ShapingSpec(20, 200.0, 800.0, -0.9, 1.15),
}

_T1 = TrackingSpec(0.9879, 10, 1100.0, 1.0500, 1.0000, 2582.0, 40.0, 5.0, 5000.0)
_T2 = TrackingSpec(1.0537, 10, 1100.0, 0.9680, 0.8000, 2582.0, 40.0, 5.0, 5000.0)
_T3 = TrackingSpec(1.1028, 15, 1050.0, 1.0125, 0.7500, 2582.0, 40.0, 5.0, 5000.0)
_T4 = TrackingSpec(1.2129, 15, 1000.0, 1.0571, 0.7000, 2582.0, 40.0, 5.0, 5000.0)

#: Table V: experimental tracking controllers, Cases 1-7 (4-7 identical, as printed).
TRACKING_TABLE: dict[int, TrackingSpec] = {1: _T1, 2: _T2, 3: _T3, 4: _T4, 5: _T4, 6: _T4, 7: _T4}

_LEAD = {1: None, 2: 5, 3: 10, 4: 15, 5: 20, 6: 15, 7: 20}

#: The seven cases.
CASES: dict[int, CaseSpec] = {
    k: CaseSpec(
        k,
        None if _LEAD[k] is None else float(_LEAD[k]),
        TRACKING_TABLE[k],
        None if _LEAD[k] is None else CGLP_TABLE[_LEAD[k]],
        SHAPING_TABLE.get(k),
    )
    for k in range(1, 8)
}


#: Table III (simulated): ``{case: (omega_b [Hz], PM [deg], GM [dB])}``.
TABLE_III: dict[int, tuple[float, float, float]] = {
    1: (265.5, 60.3, 6.3), 2: (278.0, 61.6, 6.1), 3: (288.9, 62.3, 6.2), 4: (309.3, 62.4, 6.2),
    5: (329.3, 61.9, 6.3), 6: (311.0, 61.0, 6.2), 7: (330.5, 61.7, 6.4),
}

#: Table VI (experimental): ``{case: (omega_b [Hz], PM [deg], GM [dB], omega_c [Hz])}``.
TABLE_VI: dict[int, tuple[float, float, float, float]] = {
    1: (270.4, 60.6, 6.3, 809.1), 2: (274.2, 62.1, 6.3, 805.4), 3: (292.4, 61.2, 6.6, 824.1),
    4: (310.5, 61.5, 6.7, 827.9), 5: (325.1, 62.2, 6.6, 843.3), 6: (313.3, 60.0, 6.7, 827.9),
    7: (325.1, 61.7, 6.6, 843.3),
}


def case_spec(k: int) -> CaseSpec:
    """The :class:`CaseSpec` of Case ``k`` (1-7).

    Parameters
    ----------
    k : int
        Case number 1..7.

    Returns
    -------
    CaseSpec
        The case's entry of :data:`CASES`.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7 (numpy integers are accepted).
    """
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or int(k) not in CASES:
        raise ValueError(f"case must be an integer 1..7; got {k!r}")
    return CASES[int(k)]


def tracking_controller(spec: TrackingSpec) -> ct.TransferFunction:
    """``C_t = k_p (1 + w_i/s) N_1 N_2 w_lpf/(s + w_lpf)`` (paper Eq. 14-15).

    Parameters
    ----------
    spec : TrackingSpec
        The controller's parameters (frequencies in Hz, converted to rad/s here).

    Returns
    -------
    control.TransferFunction
        ``C_t``.
    """
    return (
        pi_controller(spec.k_p, hz_to_rad(spec.f_i_hz))
        * notch(hz_to_rad(spec.f_N1_hz), spec.Q_11, spec.Q_12)
        * notch(hz_to_rad(spec.f_N2_hz), spec.Q_21, spec.Q_22)
        * lowpass(hz_to_rad(spec.f_lpf_hz))
    )


def case_cglp(k: int) -> CgLp | None:
    """The CgLp of Case ``k`` from Table II's (omega_l, omega_f), or None for Case 1.

    Parameters
    ----------
    k : int
        Case number 1..7.

    Returns
    -------
    resetlab.cglp.CgLp or None
        The CgLp with reset factor ``gamma_r = 0``; None for Case 1.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.
    """
    spec = case_spec(k).cglp
    if spec is None:
        return None
    return CgLp.from_corners(hz_to_rad(spec.f_l_hz), hz_to_rad(spec.f_f_hz), CGLP_GAMMA)


def case_shaping(k: int, fit_order: int = 2) -> ct.TransferFunction | None:
    """The shaping filter ``C_s`` of Case ``k`` (Table IV, Eq. 22), or None.

    Parameters
    ----------
    k : int
        Case number 1..7.
    fit_order : int
        Order of the rational approximation of the fractional term
        (:func:`resetlab.lti.shaping_filter`).

    Returns
    -------
    control.TransferFunction or None
        ``C_s`` for Cases 6 and 7; None for the others.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.
    """
    spec = case_spec(k).shaping
    if spec is None:
        return None
    cg = case_cglp(k)
    return shaping_filter(cg.reset_element.base_linear, hz_to_rad(spec.f_L_hz),
                          hz_to_rad(spec.f_H_hz), spec.lam, spec.Q, fit_order=fit_order)


def case_loop_blocks(k: int, plant) -> dict:
    """The blocks of Case ``k`` around ``plant``: damping, tracking, reset, shaping.

    Damping: the NRC with ``k = gamma/|G(0)|``, ``omega_a = n omega_n``
    (gamma = 1, n = 8, omega_n = 710 Hz). Tracking: ``C_t`` of Table V, with
    the CgLp's ``k_c C_l`` in series for Cases 2-7.

    Parameters
    ----------
    k : int
        Case number 1..7.
    plant : control.LTI or plant object
        The plant; its DC gain sets the NRC's gain (a plant object's ``dc_gain``, an LTI's
        response at 1e-9 rad/s).

    Returns
    -------
    dict
        ``"damping"`` (the NRC), ``"tracking"``, ``"reset"`` (the CgLp's reset element or
        None) and ``"shaping"`` (``C_s`` or None): keyword arguments of
        :class:`~resetlab.loop.DualLoop`.

    Raises
    ------
    TypeError
        If ``plant`` is neither a python-control LTI nor a callable plant object.
    ValueError
        If ``k`` is not an integer 1..7.
    """
    if not (isinstance(plant, ct.LTI) or callable(plant)):
        raise TypeError(f"plant must be a python-control LTI or a plant object; "
                        f"got {type(plant).__name__}")
    spec = case_spec(k)
    if hasattr(plant, "dc_gain"):  # a plant object of resetlab.plant
        g0 = float(plant.dc_gain)
    else:  # any LTI (or data reaching down to ~0 rad/s)
        g0 = float(np.real(evaluate(plant, np.array([1e-9]))[0]))
    damping = nrc(nrc_gain(g0, NRC_GAMMA), NRC_N * hz_to_rad(F_FIRST_RESONANCE_HZ))
    c_t = tracking_controller(spec.tracking)
    cg = case_cglp(k)
    return {
        "damping": damping,
        "tracking": c_t if cg is None else cg.linear_part * c_t,
        "reset": None if cg is None else cg.reset_element,
        "shaping": case_shaping(k),
    }


def paper_case(k: int, plant=None, check_stability: bool = True) -> DualLoop:
    """The :class:`~resetlab.loop.DualLoop` of the paper's Case ``k`` (1-7).

    Parameters
    ----------
    k : int
        Case number 1..7.
    plant : optional
        The plant; default the calibrated P-621.1CD model
        (:func:`resetlab.paper.load_stage`).
    check_stability : bool
        Raise if the base-linear closed loop is unstable.

    Returns
    -------
    resetlab.loop.DualLoop
        The case's loop.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.
    TypeError
        If ``plant`` is neither a python-control LTI nor a callable plant object.
    resetlab.loop.UnstableLoopError
        If ``check_stability`` and the base-linear closed loop is unstable.

    Examples
    --------
    >>> from resetlab.paper import paper_case
    >>> loop = paper_case(7)
    >>> loop.reset is not None and loop.shaping is not None
    True
    """
    case_spec(k)
    plant = load_stage() if plant is None else plant
    return DualLoop(plant, **case_loop_blocks(k, plant), check_stability=check_stability)


_TABLE_V_FIELDS = (("k_p", "k_p", "1"), ("f_i_hz", "omega_i", "Hz"), ("f_N1_hz", "omega_N1", "Hz"),
                   ("Q_11", "Q_11", "1"), ("Q_12", "Q_12", "1"), ("f_N2_hz", "omega_N2", "Hz"),
                   ("Q_21", "Q_21", "1"), ("Q_22", "Q_22", "1"), ("f_lpf_hz", "omega_lpf", "Hz"))


def tracking_rows(artefact: str, case: int, spec: TrackingSpec) -> list:
    """Result rows of one tracking controller in Table V's quantities and units.

    Parameters
    ----------
    artefact : str
        The artefact the rows belong to (a column of ``build/results/``).
    case : int
        The case number of the rows.
    spec : TrackingSpec
        The controller.

    Returns
    -------
    list of resetlab.paper.results.ResultRow
        One row per field of Table V (``k_p``, ``omega_i`` [Hz], ... ``omega_lpf`` [Hz]).
    """
    return [result(artefact, case, q, getattr(spec, f), u) for f, q, u in _TABLE_V_FIELDS]
