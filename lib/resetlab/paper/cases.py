"""The paper's seven cases: their controller files, Tables III and VI, and the paper's constants.

Each case's controller (Tables II, IV and V with the NRC of Sec. III-C) is one
file of :mod:`resetlab.paper.spec`'s schema, shipped as package data
(``resetlab/paper/data/specs/case1.json`` .. ``case7.json``, transcribed as
printed: Hz, deg, dimensionless, with unit-suffixed names): :func:`paper_spec`
reads one, and :func:`paper_case` is its loop around the calibrated stage.
There is no other description of the cases and no other loop builder; the
tests hold every value of the files against ``expected/``. Case 1 is the
linear baseline; Cases 2-5 add a CgLp with 5, 10, 15, 20 deg phase lead
(Table II's columns, :data:`PHASE_LEAD_DEG`); Cases 6 and 7 are Cases 4 and 5
with the shaping filter of Table IV. Tables III and VI are the published
results the calibration and the tuning aim at.
"""

from __future__ import annotations

import numbers
from dataclasses import replace
from importlib import resources

import control as ct

from ..cglp import CgLp
from ..loop import DualLoop
from .results import result
from .spec import SPECS_RESOURCE, ControllerSpec, TrackingBlock, spec_from_json
from .stage import load_stage

__all__ = [
    "CASES",
    "PHASE_LEAD_DEG",
    "TABLE_III",
    "TABLE_VI",
    "NRC_GAMMA",
    "NRC_N",
    "F_FIRST_RESONANCE_HZ",
    "SAMPLE_TIME",
    "CGLP_GAMMA",
    "case_number",
    "paper_spec",
    "paper_case",
    "case_cglp",
    "case_shaping",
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

#: The case numbers.
CASES: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7)

#: The phase lead of each case's CgLp [deg] (the column of Table II it takes; Tables III,
#: IV and VI print it too); None for the linear Case 1.
PHASE_LEAD_DEG: dict[int, float | None] = {1: None, 2: 5.0, 3: 10.0, 4: 15.0, 5: 20.0,
                                           6: 15.0, 7: 20.0}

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


def case_number(k: int) -> int:
    """``k`` as a case number, checked.

    Parameters
    ----------
    k : int
        Case number 1..7 (numpy integers are accepted).

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.paper.cases import case_number
    >>> case_number(np.int64(3))
    3
    """
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or int(k) not in CASES:
        raise ValueError(f"case must be an integer 1..7; got {k!r}")
    return int(k)


def paper_spec(k: int) -> ControllerSpec:
    """The paper's Case ``k`` (1-7): its controller file ``resetlab/paper/data/specs/case<k>.json``.

    Read through :mod:`importlib.resources`, so it works from a wheel as from a checkout.

    Parameters
    ----------
    k : int
        Case number 1..7.

    Returns
    -------
    resetlab.paper.spec.ControllerSpec
        Its :meth:`~resetlab.paper.spec.ControllerSpec.loop` is :func:`paper_case` ``(k)``.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.

    Examples
    --------
    >>> from resetlab.paper import paper_spec
    >>> spec = paper_spec(6)
    >>> spec.name, spec.reset.f_l_hz, spec.shaping.lam
    ('Case 6', 205.548, -0.4)
    """
    resource = f"{SPECS_RESOURCE}/case{case_number(k)}.json"
    text = resources.files(__package__).joinpath(resource).read_text(encoding="utf-8")
    return spec_from_json(text, f"package data resetlab.paper/{resource}")


def paper_case(k: int, plant=None, check_stability: bool = True) -> DualLoop:
    """The :class:`~resetlab.loop.DualLoop` of the paper's Case ``k`` (1-7): its file's loop.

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
        ``paper_spec(k).loop(plant, check_stability)``.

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
    spec = paper_spec(k)
    return spec.loop(load_stage() if plant is None else plant, check_stability=check_stability)


def case_cglp(k: int) -> CgLp | None:
    """The CgLp of Case ``k``'s file (Table II's omega_l, omega_f, ``gamma_r = 0``), or None.

    Parameters
    ----------
    k : int
        Case number 1..7.

    Returns
    -------
    resetlab.cglp.CgLp or None
        None for Case 1.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.
    """
    reset = paper_spec(k).reset
    return None if reset is None else reset.build()


def case_shaping(k: int, fit_order: int | None = None) -> ct.TransferFunction | None:
    """The shaping filter ``C_s`` of Case ``k``'s file (Table IV, Eq. 22), or None.

    Parameters
    ----------
    k : int
        Case number 1..7.
    fit_order : int, optional
        Order of the rational approximation of the fractional term
        (:func:`resetlab.lti.shaping_filter`); default the file's (the paper's 2).

    Returns
    -------
    control.TransferFunction or None
        ``C_s`` for Cases 6 and 7; None for the others.

    Raises
    ------
    ValueError
        If ``k`` is not an integer 1..7.
    resetlab.paper.spec.SpecError
        If ``fit_order`` is not an integer 1..8.
    """
    spec = paper_spec(k)
    if spec.shaping is None:
        return None
    shaping = spec.shaping if fit_order is None else replace(spec.shaping, fit_order=fit_order)
    return shaping.build(spec.reset.build().reset_element.base_linear)


def tracking_rows(artefact: str, case: int, tracking: TrackingBlock) -> list:
    """Result rows of one tracking controller in Table V's quantities and units.

    Parameters
    ----------
    artefact : str
        The artefact the rows belong to (a column of ``build/results/``).
    case : int
        The case number of the rows.
    tracking : resetlab.paper.spec.TrackingBlock
        The controller, with Table V's two notches.

    Returns
    -------
    list of resetlab.paper.results.ResultRow
        ``k_p``, ``omega_i`` [Hz], ``omega_N1`` [Hz], ``Q_11``, ``Q_12``, ``omega_N2`` [Hz],
        ``Q_21``, ``Q_22`` and ``omega_lpf`` [Hz].

    Raises
    ------
    ValueError
        If ``tracking`` does not have exactly two notches.
    """
    if len(tracking.notches) != 2:
        raise ValueError(f"tracking must have Table V's two notches; got "
                         f"{len(tracking.notches)}")
    rows = [result(artefact, case, "k_p", tracking.k_p, "1"),
            result(artefact, case, "omega_i", tracking.f_i_hz, "Hz")]
    for j, n in enumerate(tracking.notches, start=1):
        rows += [result(artefact, case, f"omega_N{j}", n.f_hz, "Hz"),
                 result(artefact, case, f"Q_{j}1", n.q_num, "1"),
                 result(artefact, case, f"Q_{j}2", n.q_den, "1")]
    return rows + [result(artefact, case, "omega_lpf", tracking.f_lpf_hz, "Hz")]
