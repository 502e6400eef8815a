"""Controllers as small JSON files: the schema ``resetlab.controller/1``, loader and paper cases.

A controller for the paper's dual loop (Fig. 2: an inner damping loop ``C_d``, a
tracking controller ``C_t`` with a reset element ``R`` and a shaping filter
``C_s`` in its trigger path) is written as a JSON object; :func:`load_spec`
reads it, checks it against the format's JSON Schema and then the relations between its
fields, into a :class:`ControllerSpec` (a tree of frozen dataclasses, each block checked
the same way when it is built in Python), and :meth:`ControllerSpec.loop` builds the
:class:`~resetlab.loop.DualLoop` around the calibrated stage (or any plant).
The paper's seven cases are shipped as such files
(``resetlab/paper/data/specs/case1.json`` .. ``case7.json``, read with
:func:`resetlab.paper.paper_spec`), so a new idea is compared with them in the same terms::

    from resetlab.paper import paper_spec
    from resetlab.paper.spec import load_spec
    mine = load_spec("my_controller.json").loop()
    case7 = paper_spec(7).loop()

``load_spec(path).loop()`` is the one documented way (there is no
``load_spec_loop``): a spec is useful before it is a loop (printed, changed with
:func:`dataclasses.replace`, saved with :func:`save_spec`, built around several
plants), and a wrapper would only repeat ``loop``'s parameters.

Schema ``resetlab.controller/1``
--------------------------------
The format is stated by its JSON Schema (draft 2020-12), shipped with the package as
``resetlab/paper/data/schema/controller.schema.json`` (``$id``
``urn:resetlab:schema:resetlab.controller/1``; any JSON Schema tool validates a file with
it): every field's type, range, whether it is required, and its meaning and unit. The
loader validates with it (jsonschema, :mod:`resetlab.paper._spec_fields`); what a schema
cannot state is checked after it: a field above another (``f_f_hz > f_l_hz``,
``f_H_hz > f_L_hz``), a reachable phase lead, a proper and (as a shaping filter) stable
``tf`` block, a reset element's shapes, and no key twice in one object. The tables below
say the same in the paper's terms.

Values are in the paper's units with the unit in the name (``_hz``: Hz,
``_deg``: degrees; no suffix: dimensionless), except inside the matrices and
coefficients of ``element`` and ``tf`` blocks, which are SI with angular
frequency in rad/s (``s`` in rad/s, ``A_R`` in 1/s), as python-control and
:class:`~resetlab.reset.ResetElement` take them. Every field is required unless
marked optional; a block that may be absent is given as ``null``. An unknown
field is refused (the message lists the allowed ones, and suggests the right
name for a wrong unit suffix such as ``f_i_rad`` or ``f_i`` for ``f_i_hz``).

=========================  =========  =====  ==================================================
field                      type       unit   allowed values
=========================  =========  =====  ==================================================
``schema``                 string            ``"resetlab.controller/1"``
``name``                   string            non-empty
``description``            string            any; optional (default ``""``)
``damping``                object            ``nrc`` or ``tf`` (below); ``null``: no damping loop
``tracking``               object            the tracking controller ``C_t`` (below)
``reset``                  object            ``cglp`` (by corners or by phase lead), ``element``;
                                             ``null``: a linear loop
``shaping``                object            ``paper`` or ``tf``; ``null``: none (trigger ``e_r``).
                                             Needs a reset element
=========================  =========  =====  ==================================================

**damping**, ``{"type": "nrc"}``: the NRC ``C_d = k (s - w_a)/(s + w_a)`` with
``k = gamma/|G(0)|`` of the plant the loop is built around (paper Eq. 13).

=========================  =========  =====  ==================================================
``type``                   string            ``"nrc"``
``gamma``                  number     1      > 0 (the paper: 1)
``f_a_hz``                 number     Hz     > 0, the corner ``w_a/(2 pi) = n f_n`` (the paper:
                                             8 x 710 Hz = 5680 Hz)
=========================  =========  =====  ==================================================

**tracking**: ``C_t = k_p (1 + w_i/s) N_1 ... N_m w_lpf/(s + w_lpf)`` (Eq. 14),
each notch ``N_j`` of Eq. (15); the paper's Table V has two.

=========================  =========  =====  ==================================================
``k_p``                    number     1      finite, non-zero
``f_i_hz``                 number     Hz     > 0, the integrator corner ``w_i/(2 pi)``
``notches``                list              of notch objects, in series in this order; may be
                                             empty
``notches[j].f_hz``        number     Hz     > 0, the centre ``w_Nj/(2 pi)``
``notches[j].q_num``       number     1      > 0, ``Q_j1`` (numerator)
``notches[j].q_den``       number     1      > 0, ``Q_j2`` (denominator)
``f_lpf_hz``               number     Hz     > 0, the low-pass corner ``w_lpf/(2 pi)``
=========================  =========  =====  ==================================================

**reset**, ``{"type": "cglp"}``: the CgLp ``R k_c C_l`` of Eq. (17)-(21), its PFORE
``R`` reset and ``k_c C_l`` in series before ``C_t``. Given either *by corners*
(``f_l_hz``, ``f_f_hz``, ``gamma``; as Table II, :meth:`resetlab.CgLp.from_corners`)
or *by phase lead* (``phase_lead_deg``, ``f_c_hz``, ``f_l_hz``, ``gamma``; the
``omega_f`` of that lead is solved by :func:`resetlab.design_cglp`, for the CgLp
alone: without the shaping filter, as the paper designs Table II); by phase lead when
``phase_lead_deg`` or ``f_c_hz`` is given, never both ways.

=========================  =========  =====  ==================================================
``type``                   string            ``"cglp"``
``f_l_hz``                 number     Hz     > 0, the lead corner ``w_l/(2 pi)``
``f_f_hz``                 number     Hz     > ``f_l_hz``, the lag corner (by corners)
``phase_lead_deg``         number     deg    > 0, the first-harmonic phase at ``f_c_hz`` (by
                                             phase lead); one a CgLp reaches there
``f_c_hz``                 number     Hz     > 0, where that phase is wanted (by phase lead)
``gamma``                  number     1      in (-1, 1], the reset factor ``gamma_r = A_rho``
                                             (the paper: 0)
=========================  =========  =====  ==================================================

**reset**, ``{"type": "element"}``: a general reset element
``(A_R, B_R, C_R, D_R, A_rho)`` of Eq. (1) with ``n`` states (SI units, rad/s).

=========================  =========  =====  ==================================================
``type``                   string            ``"element"``
``A_R``                    matrix     1/s    ``n x n`` list of rows, finite
``B_R``                    list              ``n`` numbers (the column)
``C_R``                    list              ``n`` numbers (the row)
``D_R``                    number            finite, the feedthrough
``A_rho``                  matrix     1      ``n x n`` diagonal, every ``|gamma_i| <= 1``
``linear_part``            object            optional: a ``tf`` in series before ``C_t`` (as a
                                             CgLp's ``k_c C_l``), or ``null`` (default)
=========================  =========  =====  ==================================================

**shaping**, ``{"type": "paper"}``: ``C_s = R_bl/(N_s1 N_s2 C_L)`` of Eq. (22)-(24),
``R_bl`` the base-linear reset element (the CgLp's PFORE), ``C_L`` replaced by
its rational fit (:func:`resetlab.lti.shaping_filter`).

=========================  =========  =====  ==================================================
``type``                   string            ``"paper"``
``f_L_hz``                 number     Hz     > 0, the lower bound ``w_L/(2 pi)``
``f_H_hz``                 number     Hz     > ``f_L_hz``, the upper bound ``w_H/(2 pi)``
``lambda``                 number     1      finite, the fractional exponent of ``C_L``
``Q``                      number     1      > 0, the notches' quality factor
``fit_order``              integer           1..8, order of the fit of ``C_L`` (the paper: 2);
                                             2.0 is 2, as JSON Schema reads it
=========================  =========  =====  ==================================================

**tf** blocks (``damping``, ``shaping``, ``reset.linear_part``),
``{"type": "tf", "num": [...], "den": [...]}``: coefficients in descending
powers of ``s`` [s in rad/s], finite, ``den`` non-empty with a non-zero leading
coefficient, proper (``deg num <= deg den``); a shaping ``tf`` must be stable.

**Bounds.** Numbers are refused beyond bounds no physical controller reaches (each
message names the field, the value and the bound; the reasons are the descriptions of
the schema's kinds of value, ``$defs/frequency_hz`` and the others): a frequency ``_hz``
in ``[1e-6, 1e9]`` Hz, a quality factor (``q_num``, ``q_den``, ``Q``) in ``[1e-6, 1e6]``,
a ``tf`` coefficient at most ``1e100`` in magnitude, ``lambda`` at most 8, a reset factor
``A_rho[i][i]`` at most 1, every other number (gains,
``D_R``, the entries of ``A_R``, ``B_R``, ``C_R``) at most ``1e15``; a block holds at
most 32 notches, reset-element states or polynomial degree. A file is read up to
1 MiB, as UTF-8 (a byte-order mark dropped), its lists and objects nested at most 64
levels.

Errors name the field by its path (``tracking.notches[1].q_num``), its value
and what is allowed, and start with the file they come from; of several, the one
highest in the file (an unknown field before a missing one) is raised:
:class:`SpecError` (a ``ValueError``: missing, unknown or out-of-range fields,
an unknown schema version, an unreachable phase lead) or
:class:`SpecTypeError` (a ``TypeError``: a value of the wrong JSON type). A
spec whose base-linear loop is unstable around the plant raises
:class:`~resetlab.loop.UnstableLoopError` from :meth:`ControllerSpec.loop`,
naming the spec.

Examples
--------
>>> import numpy as np
>>> from resetlab.paper import paper_case
>>> from resetlab.paper import paper_spec
>>> spec = paper_spec(7)
>>> spec.reset
CgLpCorners(f_l_hz=181.2853, f_f_hz=882.7832, gamma=0.0)
>>> w = np.geomspace(100.0, 1e4, 50)
>>> bool(np.array_equal(spec.loop().open_loop(w), paper_case(7).open_loop(w)))
True
"""

from __future__ import annotations

import json
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import control as ct
import numpy as np

from .._files import FileContentError, parse_json, read_user_text, write_text
from ..cglp import CgLp, cglp_omega_r, design_cglp
from ..hosidf import hosidf
from ..loop import DualLoop, UnstableLoopError
from ..lti import evaluate, lowpass, notch, nrc, nrc_gain, pi_controller, shaping_filter
from ..reset import ResetElement
from ..units import deg_to_rad, hz_to_rad, rad_to_deg
from ._spec_fields import (
    FieldError,
    SpecError,
    SpecTypeError,
    at_field,
    check_instance,
    join_path,
    plain,
    set_fields,
    show,
    validate,
)
from .stage import load_stage

__all__ = [
    "SCHEMA",
    "SPECS_RESOURCE",
    "SpecError",
    "SpecTypeError",
    "NrcDamping",
    "TfBlock",
    "NotchBlock",
    "TrackingBlock",
    "CgLpCorners",
    "CgLpPhaseLead",
    "ResetMatrices",
    "PaperShaping",
    "ControllerSpec",
    "load_spec",
    "save_spec",
    "spec_to_json",
    "spec_from_json",
]

#: The schema (and version) this module reads and writes.
SCHEMA = "resetlab.controller/1"
#: The folder of the seven case files inside the package.
SPECS_RESOURCE = "data/specs"
#: Largest controller file read [bytes]: with the largest blocks allowed (32 states, 32
#: notches) a file stays below 100 kB; a larger one is no controller file.
SPEC_MAX_BYTES = 2**20
#: What a block's arithmetic raises when its numbers, each within the bounds, still meet
#: beyond floating point (an ill-conditioned fit, an overflow): refused naming the spec. A
#: RuntimeWarning is among them for a run that turns warnings into errors (``-W error``).
_NUMERICAL_ERRORS = (np.linalg.LinAlgError, OverflowError, ZeroDivisionError,
                     FloatingPointError, RuntimeWarning)


def _normal(value: object) -> object:
    """A checked field's value as the block keeps it: numbers as floats, lists as tuples."""
    if isinstance(value, list | tuple):
        return tuple(_normal(v) for v in value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    return value


def _above(value: float, name: str, low: float, low_name: str) -> None:
    """Refuse a frequency [Hz] not above another field's (the schema cannot compare fields)."""
    if value <= low:
        raise SpecError(name, f"must be > {low_name} = {low!r} [Hz]; got {value!r}")


class _Block:
    """What every block has: its JSON ``type``, its fields (JSON key, attribute), its
    definition in the schema, the checks made on construction and ``to_dict``.

    A block checks itself (:meth:`__post_init__`), so that one built in Python is checked
    as one read from a file: the blocks it holds are of the right classes, its JSON object
    is valid against its ``$defs`` entry of the schema (``_DEF``), and then
    :meth:`_check` makes the checks the schema cannot (relations between fields).
    """

    _TYPE: str | None = None
    _FIELDS: tuple[tuple[str, str], ...] = ()
    _DEF = ""
    _INTEGERS: tuple[str, ...] = ()
    #: attribute -> (classes, None allowed) of the blocks it holds
    _BLOCKS: dict[str, tuple[tuple[type, ...], bool]] = {}

    def __post_init__(self) -> None:
        for attr, (kinds, allow_none) in self._BLOCKS.items():
            check_instance(getattr(self, attr), attr, kinds, allow_none)
        validate(self.to_dict(), self._DEF, deep=False)
        set_fields(self, **{attr: int(v) if attr in self._INTEGERS else _normal(v)
                            for attr, v in ((a, getattr(self, a)) for _, a in self._FIELDS)})
        self._check()

    def _check(self) -> None:
        """The checks beside the schema (relations between fields); none by default."""

    def to_dict(self) -> dict:
        """The block as JSON data (what :func:`save_spec` writes).

        Returns
        -------
        dict
            ``type`` first (for typed blocks), then the fields in schema order.
        """
        head = {} if self._TYPE is None else {"type": self._TYPE}
        return head | {key: plain(getattr(self, attr)) for key, attr in self._FIELDS}


# -- blocks -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class NrcDamping(_Block):
    """Damping block ``{"type": "nrc"}``: the NRC ``k (s - w_a)/(s + w_a)``, ``k = gamma/|G(0)|``.

    Parameters
    ----------
    gamma : float
        Fraction of the full inner-loop DC gain [-], > 0 (the paper: 1).
    f_a_hz : float
        Corner ``w_a/(2 pi) = n f_n`` [Hz], > 0 (the paper: 8 x 710 Hz).

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field, for a value out of range or of the wrong type.

    Notes
    -----
    Paper Eq. (13), with ``k = gamma |G(0)|^-1`` and ``omega_a = n omega_n``.

    Examples
    --------
    >>> from resetlab.paper.spec import NrcDamping
    >>> NrcDamping(1.0, 5680.0).to_dict()
    {'type': 'nrc', 'gamma': 1.0, 'f_a_hz': 5680.0}
    """

    gamma: float
    f_a_hz: float
    _TYPE = _DEF = "nrc"
    _FIELDS = (("gamma", "gamma"), ("f_a_hz", "f_a_hz"))

    def build(self, plant: object) -> ct.TransferFunction:
        """The NRC for ``plant`` (its gain from the plant's DC gain).

        Parameters
        ----------
        plant : control.LTI or plant object
            The plant; ``plant.dc_gain`` is used when it has one, else its response
            near 0 rad/s.

        Returns
        -------
        control.TransferFunction

        Raises
        ------
        SpecError
            If the plant has no finite non-zero DC gain (field ``damping``).
        """
        try:
            if hasattr(plant, "dc_gain"):  # a plant object of resetlab.plant
                g0 = float(plant.dc_gain)
            else:  # any LTI (or data reaching down to ~0 rad/s)
                g0 = float(np.real(evaluate(plant, np.array([1e-9]))[0]))
            k = nrc_gain(g0, self.gamma)
        except ValueError as exc:
            raise SpecError("", f"the NRC gain gamma/|G(0)| needs the plant's DC gain: "
                                f"{exc}") from None
        return nrc(k, hz_to_rad(self.f_a_hz))


@dataclass(frozen=True)
class TfBlock(_Block):
    """A ``{"type": "tf"}`` block: ``num(s)/den(s)``, coefficients descending in ``s`` [rad/s].

    Parameters
    ----------
    num, den : sequence of float
        Numerator and denominator coefficients, highest power first, finite;
        ``den`` non-empty with a non-zero leading coefficient; ``deg num <= deg den``.

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field (``num``, ``den[2]``, ...).

    Examples
    --------
    >>> from resetlab.paper.spec import TfBlock
    >>> lag = TfBlock([1.0], [1e-3, 1.0])  # 1/(1 + s/1000)
    >>> lag.poles().tolist(), float(lag.build().dcgain())
    ([(-1000+0j)], 1.0)
    """

    num: tuple[float, ...]
    den: tuple[float, ...]
    _TYPE = _DEF = "tf"
    _FIELDS = (("num", "num"), ("den", "den"))

    def _check(self) -> None:
        num, den = self.num, self.den
        degree = len(num) - 1 - next((i for i, v in enumerate(num) if v != 0), len(num) - 1)
        if degree > len(den) - 1:
            raise SpecError("num", f"has degree {degree} above den's {len(den) - 1}: the "
                                   f"block must be proper (deg num <= deg den)")

    def build(self) -> ct.TransferFunction:
        """The transfer function.

        Returns
        -------
        control.TransferFunction
        """
        return ct.tf(list(self.num), list(self.den))

    def poles(self) -> np.ndarray:
        """Poles [rad/s], the roots of ``den``.

        Returns
        -------
        ndarray of complex
        """
        return np.roots(self.den).astype(complex)


@dataclass(frozen=True)
class NotchBlock(_Block):
    """One notch ``N_j`` of the tracking controller (paper Eq. 15).

    Parameters
    ----------
    f_hz : float
        Centre ``w_Nj/(2 pi)`` [Hz], > 0.
    q_num, q_den : float
        Quality factors ``Q_j1`` (numerator) and ``Q_j2`` (denominator) [-], > 0.

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field.

    Examples
    --------
    >>> from resetlab.paper.spec import NotchBlock
    >>> NotchBlock(2582.0, 40.0, 5.0).to_dict()
    {'f_hz': 2582.0, 'q_num': 40.0, 'q_den': 5.0}
    """

    f_hz: float
    q_num: float
    q_den: float
    _FIELDS = (("f_hz", "f_hz"), ("q_num", "q_num"), ("q_den", "q_den"))
    _DEF = "notch"

    def build(self) -> ct.TransferFunction:
        """The notch filter (:func:`resetlab.lti.notch`).

        Returns
        -------
        control.TransferFunction
        """
        return notch(hz_to_rad(self.f_hz), self.q_num, self.q_den)


@dataclass(frozen=True)
class TrackingBlock(_Block):
    """The tracking controller ``C_t = k_p (1 + w_i/s) N_1 ... N_m w_lpf/(s + w_lpf)``.

    Parameters
    ----------
    k_p : float
        Proportional gain [-], finite and non-zero.
    f_i_hz : float
        Integrator corner ``w_i/(2 pi)`` [Hz], > 0.
    notches : sequence of NotchBlock
        The notches, in series in this order (the paper: two); may be empty.
    f_lpf_hz : float
        Low-pass corner ``w_lpf/(2 pi)`` [Hz], > 0.

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field.

    Notes
    -----
    Paper Eq. (14)-(15), the factors multiplied in that order.

    Examples
    --------
    >>> from resetlab.paper.spec import NotchBlock, TrackingBlock
    >>> c_t = TrackingBlock(1.2, 15.0, [NotchBlock(2582.0, 40.0, 5.0)], 5000.0).build()
    >>> c_t.poles().size  # integrator, notch, low-pass
    4
    """

    k_p: float
    f_i_hz: float
    notches: tuple[NotchBlock, ...]
    f_lpf_hz: float
    _FIELDS = (("k_p", "k_p"), ("f_i_hz", "f_i_hz"), ("notches", "notches"),
               ("f_lpf_hz", "f_lpf_hz"))
    _DEF = "tracking"

    def __post_init__(self) -> None:
        if isinstance(self.notches, list | tuple):  # else the schema names the type
            for i, n in enumerate(self.notches):
                check_instance(n, f"notches[{i}]", (NotchBlock,), False)
        super().__post_init__()

    def build(self) -> ct.TransferFunction:
        """``C_t(s)``.

        Returns
        -------
        control.TransferFunction
        """
        c_t = pi_controller(self.k_p, hz_to_rad(self.f_i_hz))
        for n in self.notches:
            c_t = c_t * n.build()
        return c_t * lowpass(hz_to_rad(self.f_lpf_hz))

    def with_notch(self, j: int, **fields: float) -> TrackingBlock:
        """This controller with fields of its notch ``j`` replaced.

        Parameters
        ----------
        j : int
            The notch's index in ``notches`` (0: ``N_1``).
        **fields : float
            New values of ``f_hz``, ``q_num``, ``q_den``.

        Returns
        -------
        TrackingBlock

        Raises
        ------
        SpecError
            If there is no notch ``j``; as :class:`NotchBlock` for a field.
        TypeError
            If a field is not one of a notch's.

        Examples
        --------
        >>> from resetlab.paper import paper_spec
        >>> paper_spec(7).tracking.with_notch(0, f_hz=990.0).notches[0]
        NotchBlock(f_hz=990.0, q_num=1.0571, q_den=0.7)
        """
        if isinstance(j, bool) or not isinstance(j, numbers.Integral) \
                or not 0 <= j < len(self.notches):
            raise SpecError("notches", f"has no notch {j!r}: indices 0..{len(self.notches) - 1}")
        notches = list(self.notches)
        notches[j] = replace(notches[j], **fields)
        return replace(self, notches=tuple(notches))


@dataclass(frozen=True)
class CgLpCorners(_Block):
    """Reset block ``{"type": "cglp"}`` by corners, as Table II: ``f_l_hz < f_f_hz`` and ``gamma``.

    Parameters
    ----------
    f_l_hz : float
        Lead corner ``w_l/(2 pi)`` [Hz], > 0.
    f_f_hz : float
        Lag corner ``w_f/(2 pi)`` [Hz], > ``f_l_hz``.
    gamma : float
        Reset factor ``gamma_r`` [-], in (-1, 1].

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field.

    Examples
    --------
    >>> from resetlab.paper.spec import CgLpCorners
    >>> from resetlab.units import rad_to_hz
    >>> round(float(rad_to_hz(CgLpCorners(205.548, 672.3213, 0.0).build().omega_r)), 4)
    126.9604
    """

    f_l_hz: float
    f_f_hz: float
    gamma: float
    _TYPE, _DEF = "cglp", "cglp_corners"
    _FIELDS = (("f_l_hz", "f_l_hz"), ("f_f_hz", "f_f_hz"), ("gamma", "gamma"))

    def _check(self) -> None:
        _above(self.f_f_hz, "f_f_hz", self.f_l_hz, "f_l_hz")

    def build(self) -> CgLp:
        """The CgLp (:meth:`resetlab.CgLp.from_corners`).

        Returns
        -------
        CgLp
        """
        return CgLp.from_corners(hz_to_rad(self.f_l_hz), hz_to_rad(self.f_f_hz), self.gamma)


def _largest_lead_deg(omega_c: float, omega_l: float, gamma: float) -> float:
    """Supremum over ``omega_f > omega_l`` of the CgLp's first-harmonic phase at ``omega_c`` [deg].

    With ``a + jb`` the first HOSIDF of the bare FORE at ``omega_c``, the CgLp's is
    ``(a + jb + D_R) k_c C_l(j omega_c)`` (:func:`resetlab.design_cglp`, Notes), scanned
    over ``omega_f`` up to ``1e8 omega_l`` and its limit ``omega_f -> inf``.
    """
    wr = cglp_omega_r(omega_l, gamma)
    h = complex(hosidf(ResetElement(-wr, 1.0, wr, 0.0, gamma), np.array([omega_c]))[0])
    wf = omega_l * np.geomspace(1.0 + 1e-9, 1e8, 4000)
    phase = (np.angle(h + omega_l / (wf - omega_l)) + np.arctan(omega_c / omega_l)
             - np.arctan(omega_c / wf))  # Eq. (18)-(20): D_R, C_l; k_c > 0
    limit = np.angle(h) + np.arctan(omega_c / omega_l)
    return float(rad_to_deg(max(phase.max(), limit)))


@dataclass(frozen=True)
class CgLpPhaseLead(_Block):
    """Reset block ``{"type": "cglp"}`` by phase lead: ``omega_f`` solved for a phase at ``f_c_hz``.

    Parameters
    ----------
    phase_lead_deg : float
        Wanted first-harmonic phase of the CgLp at ``f_c_hz`` [deg], > 0 and reachable.
    f_c_hz : float
        Where the phase is wanted [Hz], > 0.
    f_l_hz : float
        Lead corner [Hz], > 0.
    gamma : float
        Reset factor ``gamma_r`` [-], in (-1, 1].

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field; ``phase_lead_deg`` when no ``omega_f > omega_l`` reaches it
        (the message gives the largest lead there is).

    Notes
    -----
    :func:`resetlab.design_cglp` (paper Eq. 17-21), for the CgLp alone (no shaping
    filter in its trigger path), as the paper designs Table II.

    Examples
    --------
    >>> from resetlab.paper.spec import CgLpPhaseLead
    >>> cg = CgLpPhaseLead(15.0, 316.2, 205.548, 0.0).build()
    >>> round(float(cg.omega_f / cg.omega_l), 3)
    3.271
    >>> CgLpPhaseLead(30.0, 316.2, 205.548, 0.0)
    Traceback (most recent call last):
    ...
    resetlab.paper.spec.SpecError: phase_lead_deg: 30.0 deg is not reachable at f_c_hz=316.2 ...
    """

    phase_lead_deg: float
    f_c_hz: float
    f_l_hz: float
    gamma: float
    _TYPE, _DEF = "cglp", "cglp_phase_lead"
    _FIELDS = (("phase_lead_deg", "phase_lead_deg"), ("f_c_hz", "f_c_hz"),
               ("f_l_hz", "f_l_hz"), ("gamma", "gamma"))

    def _check(self) -> None:
        try:
            _reset_of(self)
        except ValueError:
            top = _largest_lead_deg(hz_to_rad(self.f_c_hz), hz_to_rad(self.f_l_hz), self.gamma)
            raise SpecError("phase_lead_deg", (
                f"{self.phase_lead_deg!r} deg is not reachable at f_c_hz={self.f_c_hz!r} with "
                f"f_l_hz={self.f_l_hz!r} and gamma={self.gamma!r}: no CgLp (f_f_hz > f_l_hz) "
                f"has that phase there (resetlab.design_cglp); the most any reaches is about "
                f"{top:.3f} deg")) from None

    def build(self) -> CgLp:
        """The CgLp (:func:`resetlab.design_cglp`).

        Returns
        -------
        CgLp
        """
        return design_cglp(deg_to_rad(self.phase_lead_deg), hz_to_rad(self.f_c_hz),
                           hz_to_rad(self.f_l_hz), self.gamma)


@dataclass(frozen=True)
class ResetMatrices(_Block):
    """Reset block ``{"type": "element"}``: a general reset element (SI units, rad/s inside).

    Parameters
    ----------
    A_R : sequence of sequences of float
        ``n x n`` state matrix [1/s].
    B_R, C_R : sequence of float
        The ``n`` entries of the input column and of the output row.
    D_R : float
        Feedthrough, finite.
    A_rho : sequence of sequences of float
        ``n x n`` diagonal reset matrix, every ``|gamma_i| <= 1``.
    linear_part : TfBlock, optional
        A linear block in series before ``C_t`` (as a CgLp's ``k_c C_l``); None: none.

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field (``A_R[1][0]``, ``A_rho[0][1]``, ...).

    Notes
    -----
    Paper Eq. (1): ``x' = A_R x + B_R e_r``, ``x+ = A_rho x`` at a trigger zero
    crossing, ``u_r = C_R x + D_R e_r`` (:class:`resetlab.ResetElement`).

    Examples
    --------
    A Clegg integrator ``1/s`` that resets to zero:

    >>> from resetlab.paper.spec import ResetMatrices
    >>> R = ResetMatrices([[0.0]], [1.0], [1.0], 0.0, [[0.0]]).build()
    >>> R.n_states, R.gamma.tolist()
    (1, [0.0])
    """

    A_R: tuple[tuple[float, ...], ...]
    B_R: tuple[float, ...]
    C_R: tuple[float, ...]
    D_R: float
    A_rho: tuple[tuple[float, ...], ...]
    linear_part: TfBlock | None = None
    _TYPE = _DEF = "element"
    _FIELDS = (("A_R", "A_R"), ("B_R", "B_R"), ("C_R", "C_R"), ("D_R", "D_R"),
               ("A_rho", "A_rho"), ("linear_part", "linear_part"))
    _BLOCKS = {"linear_part": ((TfBlock,), True)}

    def _check(self) -> None:
        n = len(self.A_R)
        for name, rows in (("A_R", self.A_R), ("A_rho", self.A_rho)):
            if len(rows) != n or any(len(r) != n for r in rows):
                want = "square, n x n" if name == "A_R" else f"{n} x {n} to match A_R"
                raise SpecError(name, f"must be {want}; got rows of lengths "
                                      f"{[len(r) for r in rows]}")
        for name in ("B_R", "C_R"):
            if len(getattr(self, name)) != n:
                raise SpecError(name, f"must hold {n} numbers (one per state of A_R); "
                                      f"got {len(getattr(self, name))}")
        for i, j in ((i, j) for i in range(n) for j in range(n) if i != j):
            if self.A_rho[i][j] != 0:
                raise SpecError(f"A_rho[{i}][{j}]", f"must be 0 (A_rho is diagonal, diag("
                                                    f"gamma_1..gamma_n)); got {self.A_rho[i][j]!r}")

    def build(self) -> ResetElement:
        """The reset element.

        Returns
        -------
        ResetElement
        """
        n = len(self.A_R)
        return ResetElement(np.array(self.A_R), np.array(self.B_R).reshape(n, 1),
                            np.array(self.C_R).reshape(1, n), self.D_R, np.array(self.A_rho))


@dataclass(frozen=True)
class PaperShaping(_Block):
    """Shaping block ``{"type": "paper"}``: ``C_s = R_bl/(N_s1 N_s2 C_L)`` (paper Eq. 22-24).

    Parameters
    ----------
    f_L_hz : float
        Lower bound of the phase-lead interval ``w_L/(2 pi)`` [Hz], > 0.
    f_H_hz : float
        Upper bound ``w_H/(2 pi)`` [Hz], > ``f_L_hz``.
    lam : float
        Fractional exponent ``lambda`` of ``C_L`` [-], finite (JSON key ``lambda``).
    Q : float
        Quality factor of the notches ``N_s1``, ``N_s2`` [-], > 0.
    fit_order : int
        Order of the rational fit of ``C_L``, 1..8 (the paper: 2).

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field.

    Examples
    --------
    >>> from resetlab.paper.spec import PaperShaping
    >>> PaperShaping(200.0, 800.0, -0.9, 1.15, 2).to_dict()["lambda"]
    -0.9
    """

    f_L_hz: float
    f_H_hz: float
    lam: float
    Q: float
    fit_order: int
    _TYPE, _DEF = "paper", "paper_shaping"
    _FIELDS = (("f_L_hz", "f_L_hz"), ("f_H_hz", "f_H_hz"), ("lambda", "lam"), ("Q", "Q"),
               ("fit_order", "fit_order"))
    _INTEGERS = ("fit_order",)

    def _check(self) -> None:
        _above(self.f_H_hz, "f_H_hz", self.f_L_hz, "f_L_hz")

    def build(self, reset_bl: ct.LTI) -> ct.TransferFunction:
        """The shaping filter for the base-linear reset element ``reset_bl``.

        Parameters
        ----------
        reset_bl : control.LTI
            ``R_bl(s)`` of the reset element (a CgLp's PFORE).

        Returns
        -------
        control.TransferFunction
            :func:`resetlab.lti.shaping_filter`.
        """
        return shaping_filter(reset_bl, hz_to_rad(self.f_L_hz), hz_to_rad(self.f_H_hz),
                              self.lam, self.Q, fit_order=self.fit_order)


# -- the spec ---------------------------------------------------------------------------------
@lru_cache(maxsize=256)
def _reset_of(block: CgLpCorners | CgLpPhaseLead | ResetMatrices) -> CgLp | ResetElement:
    """``block.build()``, remembered: a design search builds the same CgLp for every gain."""
    return block.build()


@lru_cache(maxsize=256)
def _paper_shaping_of(shaping: PaperShaping, reset: CgLpCorners | CgLpPhaseLead | ResetMatrices
                      ) -> ct.TransferFunction:
    """The paper's ``C_s`` of ``shaping`` on ``reset``'s base-linear element, remembered (a
    least-squares fit)."""
    element = _reset_of(reset)
    element = element.reset_element if isinstance(element, CgLp) else element
    return shaping.build(element.base_linear)


@dataclass(frozen=True)
class ControllerSpec(_Block):
    """A controller for the dual loop, as read from a ``resetlab.controller/1`` file.

    Parameters
    ----------
    name : str
        Non-empty.
    description : str
        Free text.
    damping : NrcDamping, TfBlock or None
        ``C_d``; None: no damping loop.
    tracking : TrackingBlock
        ``C_t``.
    reset : CgLpCorners, CgLpPhaseLead, ResetMatrices or None
        The reset element; None: a linear loop.
    shaping : PaperShaping, TfBlock or None
        ``C_s`` in the reset-trigger path (needs ``reset``); a ``TfBlock`` must be stable.
    source : str
        Where the spec was read from (for messages); not compared.

    Raises
    ------
    SpecError, SpecTypeError
        Naming the field.

    See Also
    --------
    load_spec : read one from a file or JSON data.
    resetlab.paper.paper_spec : the paper's cases.

    Examples
    --------
    Case 7 with another reset factor:

    >>> from dataclasses import replace
    >>> from resetlab.paper import paper_spec
    >>> spec = paper_spec(7)
    >>> mine = replace(spec, name="Case 7, gamma_r = 0.3", reset=replace(spec.reset, gamma=0.3))
    >>> mine.loop().reset.gamma.tolist()
    [0.3]
    """

    name: str
    description: str
    damping: NrcDamping | TfBlock | None
    tracking: TrackingBlock
    reset: CgLpCorners | CgLpPhaseLead | ResetMatrices | None
    shaping: PaperShaping | TfBlock | None
    source: str = field(default="", compare=False)
    _FIELDS = (("name", "name"), ("description", "description"), ("damping", "damping"),
               ("tracking", "tracking"), ("reset", "reset"), ("shaping", "shaping"))
    _BLOCKS = {"damping": ((NrcDamping, TfBlock), True), "tracking": ((TrackingBlock,), False),
               "reset": ((CgLpCorners, CgLpPhaseLead, ResetMatrices), True),
               "shaping": ((PaperShaping, TfBlock), True)}

    def __post_init__(self) -> None:
        if not isinstance(self.source, str):  # not a field of the file
            raise SpecTypeError("source", f"must be a string; got {show(self.source)}")
        super().__post_init__()

    def _check(self) -> None:
        if isinstance(self.shaping, TfBlock):
            p = self.shaping.poles()
            if p.size and np.max(p.real) >= 0:
                raise SpecError("shaping.den", f"the shaping filter must be stable (poles in "
                                               f"the open left half-plane); got a pole at "
                                               f"{p[np.argmax(p.real)]:.6g} rad/s")

    def to_dict(self) -> dict:
        """The spec as JSON data (what :func:`save_spec` writes).

        Returns
        -------
        dict
            ``schema`` first, then the fields in schema order.
        """
        return {"schema": SCHEMA} | super().to_dict()

    def _label(self) -> str:
        return f"{self.source} (spec {self.name!r})" if self.source else f"spec {self.name!r}"

    def loop_blocks(self, plant: object = None) -> dict:
        """The loop's blocks around ``plant``: the keyword arguments of the loop.

        Parameters
        ----------
        plant : control.LTI or plant object, optional
            The plant (its DC gain sets the NRC gain); default the calibrated stage
            (:func:`resetlab.paper.load_stage`).

        Returns
        -------
        dict
            ``damping``, ``tracking`` (with a CgLp's ``k_c C_l``, or an element's
            ``linear_part``, in series before ``C_t``), ``reset`` (a
            :class:`~resetlab.reset.ResetElement` or None) and ``shaping``.

        Raises
        ------
        TypeError
            If ``plant`` is neither a python-control LTI nor a plant object.
        SpecError
            If an NRC damping block meets a plant without a finite DC gain, or the
            rational fit of the paper's shaping filter fails for its values (field
            ``shaping``).
        """
        plant = load_stage() if plant is None else plant
        if not (isinstance(plant, ct.LTI) or callable(plant)):
            raise TypeError(f"plant must be a python-control LTI or a plant object; "
                            f"got {type(plant).__name__}")
        c_t = self.tracking.build()
        element = None if self.reset is None else _reset_of(self.reset)
        if isinstance(element, CgLp):
            c_t = element.linear_part * c_t
            element = element.reset_element
        elif isinstance(self.reset, ResetMatrices) and self.reset.linear_part is not None:
            c_t = self.reset.linear_part.build() * c_t
        if isinstance(self.shaping, PaperShaping):
            try:
                shaping = _paper_shaping_of(self.shaping, self.reset)
            except (*_NUMERICAL_ERRORS, ValueError) as exc:
                raise SpecError("shaping", f"the rational fit of C_L "
                                           f"(resetlab.lti.shaping_filter) fails for these "
                                           f"values ({type(exc).__name__}: {exc}): change "
                                           f"f_L_hz, f_H_hz, lambda or fit_order",
                                self.source) from None
        else:
            shaping = None if self.shaping is None else self.shaping.build()
        if isinstance(self.damping, NrcDamping):
            try:
                damping = self.damping.build(plant)
            except SpecError as exc:
                raise exc.moved("damping", self.source) from None
        else:
            damping = None if self.damping is None else self.damping.build()
        return {"damping": damping, "tracking": c_t, "reset": element, "shaping": shaping}

    def loop(self, plant: object = None, check_stability: bool = True) -> DualLoop:
        """The :class:`~resetlab.loop.DualLoop` of this controller around ``plant``.

        Parameters
        ----------
        plant : control.LTI or plant object, optional
            The plant; default the calibrated P-621.1CD stage
            (:func:`resetlab.paper.load_stage`).
        check_stability : bool
            Raise if the base-linear closed loop is unstable.

        Returns
        -------
        DualLoop

        Raises
        ------
        UnstableLoopError
            With ``check_stability``, if the base-linear closed loop is unstable (the
            message names the spec's file and name).
        TypeError, SpecError
            As :meth:`loop_blocks`; SpecError too if the loop's arithmetic fails in
            floating point (a ``LinAlgError`` or an overflow: values, each within its
            bounds, far from a physical controller's together).

        Examples
        --------
        The linear baseline on the calibrated stage: crossover [Hz] and phase margin [deg]

        >>> import numpy as np
        >>> from resetlab.paper import paper_spec
        >>> from resetlab.units import rad_to_deg, rad_to_hz
        >>> m = paper_spec(1).loop().margins(np.geomspace(10.0, 2e4, 3000))
        >>> round(float(rad_to_hz(m.omega_b)), 1), round(float(rad_to_deg(m.phase_margin)), 1)
        (266.0, 59.7)
        """
        plant = load_stage() if plant is None else plant
        blocks = self.loop_blocks(plant)
        try:
            return DualLoop(plant, **blocks, check_stability=check_stability)
        except UnstableLoopError as exc:
            raise UnstableLoopError(f"{self._label()}: {exc}") from exc
        except _NUMERICAL_ERRORS as exc:  # e.g. a closed loop of an overflowing realisation
            raise SpecError("", f"the loop of spec {self.name!r} cannot be computed in floating "
                                f"point ({type(exc).__name__}: {exc}); a value is far from a "
                                f"physical controller's", self.source) from None


# -- reading and writing ----------------------------------------------------------------------
#: The block classes of a field, by its JSON ``type`` (a CgLp by phase lead: below).
_KINDS = {"damping": {"nrc": NrcDamping, "tf": TfBlock},
          "reset": {"cglp": CgLpCorners, "element": ResetMatrices},
          "shaping": {"paper": PaperShaping, "tf": TfBlock}, "linear_part": {"tf": TfBlock}}


def _block(cls: type, data: Mapping, path: str) -> _Block:
    """A block of class ``cls`` from its JSON object at ``path``, valid against the schema."""
    kwargs = {}
    for key, attr in cls._FIELDS:
        if key in data:
            kwargs[attr] = _value(key, data[key], join_path(path, key))
    with at_field(path):
        return cls(**kwargs)


def _value(key: str, value: object, path: str) -> object:
    """A field's value: its blocks built, any other value as it is."""
    if key == "notches":
        return tuple(_block(NotchBlock, n, f"{path}[{i}]") for i, n in enumerate(value))
    if key == "tracking":
        return _block(TrackingBlock, value, path)
    if key not in _KINDS or value is None:
        return value
    cls = _KINDS[key][value["type"]]
    if cls is CgLpCorners and "phase_lead_deg" in value:  # the schema's other form of a CgLp
        cls = CgLpPhaseLead
    return _block(cls, value, path)


def _spec_from_data(data: object, source: str) -> ControllerSpec:
    if not isinstance(data, Mapping):
        raise SpecTypeError("", f"a controller spec must be a JSON object {{...}}; "
                                f"got {show(data)}")
    if data.get("schema", SCHEMA) != SCHEMA:  # before the schema: it is this version's
        raise SpecError("schema", f"unknown schema version {show(data['schema'])}; this "
                                  f"resetlab reads {SCHEMA!r}")
    validate(data)
    return ControllerSpec(**{attr: _value(key, data.get(key, ""), key)
                             for key, attr in ControllerSpec._FIELDS}, source=source)


def _no_duplicates(pairs: list) -> dict:
    seen: dict = {}
    for key, value in pairs:
        if key in seen:
            raise SpecError("", f"duplicate field {key!r} in one JSON object")
        seen[key] = value
    return seen


def spec_from_json(text: str, source: str = "") -> ControllerSpec:
    """Read and check a controller spec from its JSON text (as :func:`load_spec` reads a file).

    Parameters
    ----------
    text : str
        The JSON text.
    source : str
        Where it comes from, for the messages (a file name); may be empty.

    Returns
    -------
    ControllerSpec

    Raises
    ------
    SpecError, SpecTypeError
        As :func:`load_spec` (invalid JSON, nesting deeper than 64 levels, a bad field),
        the messages starting with ``source``.
    TypeError
        If ``text`` or ``source`` is not a string.

    Examples
    --------
    >>> from resetlab.paper import paper_spec
    >>> from resetlab.paper.spec import spec_from_json, spec_to_json
    >>> spec_from_json(spec_to_json(paper_spec(3))) == paper_spec(3)
    True
    """
    if not isinstance(text, str) or not isinstance(source, str):
        raise TypeError(f"text and source must be strings; got {type(text).__name__} and "
                        f"{type(source).__name__}")
    try:
        try:
            data = parse_json(text, object_pairs_hook=_no_duplicates)
        except FieldError:  # a duplicate field, from the hook
            raise
        except ValueError as exc:  # not JSON, or nested more than 64 levels
            raise SpecError("", str(exc)) from None
        return _spec_from_data(data, source)
    except FieldError as exc:
        raise exc.moved(source=source) from None


def load_spec(source: str | os.PathLike | Mapping) -> ControllerSpec:
    """Read and check a controller spec (schema ``resetlab.controller/1``).

    Parameters
    ----------
    source : str, os.PathLike or Mapping
        A JSON file (a path), or the spec's data already parsed (a dict).

    Returns
    -------
    ControllerSpec
        Build its loop with :meth:`ControllerSpec.loop`.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    SpecError
        A ``ValueError`` naming the file and the field (``tracking.notches[1].q_num``):
        a file larger than 1 MiB or not UTF-8 (the byte's offset named), invalid JSON,
        lists and objects nested more than 64 levels, an unknown schema version, a
        missing or unknown field (with the allowed ones, and the right name for a wrong
        unit suffix), a value out of range or beyond the bounds of the module docstring,
        a phase lead no CgLp reaches.
    SpecTypeError
        A ``TypeError`` naming the file and the field, for a value of the wrong type.
    TypeError
        If ``source`` is neither a path nor a mapping.

    See Also
    --------
    save_spec : the inverse.

    Examples
    --------
    A linear PI with one notch and no damping loop, as data:

    >>> from resetlab.paper.spec import load_spec
    >>> spec = load_spec({
    ...     "schema": "resetlab.controller/1", "name": "PI", "damping": None,
    ...     "tracking": {"k_p": 0.5, "f_i_hz": 20.0,
    ...                  "notches": [{"f_hz": 711.5, "q_num": 1.0, "q_den": 0.7}],
    ...                  "f_lpf_hz": 5000.0},
    ...     "reset": None, "shaping": None})
    >>> spec.tracking.notches[0].q_den
    0.7
    >>> load_spec({**spec.to_dict(), "reset": {"type": "cglp", "f_l_hz": 200.0,
    ...                                        "f_f_hz": 800.0, "gamma": 1.5}})
    Traceback (most recent call last):
    ...
    resetlab.paper.spec.SpecError: reset.gamma: must be in (-1, 1] (|gamma| <= 1; ...; got 1.5
    """
    if isinstance(source, Mapping):
        try:
            return _spec_from_data(source, "")
        except FieldError as exc:
            raise exc.moved() from None
    if not isinstance(source, str | os.PathLike):
        raise TypeError(f"source must be a path (str or os.PathLike) or a mapping; "
                        f"got {type(source).__name__}")
    path = Path(source)
    try:
        text = read_user_text(path, "controller spec", max_bytes=SPEC_MAX_BYTES)
    except FileContentError as exc:  # too large, or not UTF-8
        raise SpecError("", exc.reason, str(path)) from None
    return spec_from_json(text, str(path))


def spec_to_json(spec: ControllerSpec) -> str:
    """The JSON text of ``spec`` (what :func:`save_spec` writes).

    Parameters
    ----------
    spec : ControllerSpec
        The spec.

    Returns
    -------
    str
        Indented by 2, one trailing newline; floats written exactly (``repr``).

    Raises
    ------
    TypeError
        If ``spec`` is not a ControllerSpec.

    Examples
    --------
    >>> from resetlab.paper import paper_spec
    >>> from resetlab.paper.spec import spec_to_json
    >>> spec_to_json(paper_spec(1)).splitlines()[1]
    '  "schema": "resetlab.controller/1",'
    """
    if not isinstance(spec, ControllerSpec):
        raise TypeError(f"spec must be a ControllerSpec; got {type(spec).__name__}")
    return json.dumps(spec.to_dict(), indent=2, allow_nan=False) + "\n"


def save_spec(spec: ControllerSpec, path: str | os.PathLike) -> Path:
    """Write ``spec`` as a JSON file (its folder is created); :func:`load_spec` reads it back.

    Parameters
    ----------
    spec : ControllerSpec
        The spec.
    path : str or os.PathLike
        The file (overwritten).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    TypeError
        If ``spec`` is not a ControllerSpec.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from resetlab.paper import paper_spec
    >>> from resetlab.paper.spec import load_spec, save_spec
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     load_spec(save_spec(paper_spec(6), Path(tmp) / "case6.json")) == paper_spec(6)
    True
    """
    text = spec_to_json(spec)
    return write_text(path, text)
