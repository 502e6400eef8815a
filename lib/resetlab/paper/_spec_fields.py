"""The field checks of controller files: their errors and value validators.

Shared by the blocks and the reader of :mod:`resetlab.paper.spec` (an underscore module
made for sharing): every check names the field by its path (``tracking.notches[1].q_num``),
the value as its JSON reader would write it, and what is allowed. Hand-written because the
messages name a misspelt field's nearest known name and a wrong unit suffix, which the
JSON Schema validators available do not.

**Bounds.** A number of a controller file is refused, by field, beyond bounds that no
physical controller reaches, so that a slip (``1e300``, a 400-digit integer) is named where
it is read rather than ending in an ``OverflowError`` or a ``LinAlgError`` of the loop's
arithmetic, which names nothing:

- a frequency [Hz] lies in ``[1e-6, 1e9]`` (:data:`FREQUENCY_HZ`): a micro-hertz corner
  has a period of 11.6 days, a gigahertz one lies above the clock of the fastest sampled
  controller; inside it, the squares of the angular frequencies of a few notches in series
  stay far from the doubles' range (an ``omega^2`` of ``1e-300`` underflows to 0), and
  the grids the analysis puts a decade or two around a corner stay inside the
  frequencies the core evaluates (1e-12 .. 1e12 rad/s);
- a quality factor lies in ``[1e-6, 1e6]`` (:data:`QUALITY`; the paper's are 0.7..40);
- a polynomial coefficient of a ``tf`` block [powers of rad/s] is at most ``1e100`` in
  magnitude (:data:`MAX_COEFFICIENT`: a polynomial of degree 8 with every root at 1e9 Hz
  has coefficients below 1e88);
- every other number (a gain, ``D_R``, an entry of ``A_R`` [1/s], ``B_R``, ``C_R``) is at
  most ``1e15`` in magnitude (:data:`MAX_NUMBER`: no loop gain reaches it, and ``A_R`` in
  1/s reaches it only for a corner above 1e14 Hz), and ``lambda`` at most 8
  (:data:`MAX_LAMBDA`: a fit of order <= 8 follows no steeper fractional lead);
- a block holds at most 32 notches, states or polynomial degree (:data:`MAX_ORDER`),
  checked before its items are read: a list of a million notches is refused, not built.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from contextlib import contextmanager
from typing import Any

from .._validate import describe

__all__ = ["FieldError", "SpecError", "SpecTypeError", "join_path", "at_field", "show",
           "check_number", "check_positive", "check_above", "check_integer", "check_string",
           "check_list", "check_vector", "check_matrix", "check_instance", "set_fields",
           "plain", "FREQUENCY_HZ", "QUALITY", "MAX_NUMBER", "MAX_COEFFICIENT", "MAX_LAMBDA",
           "MAX_ORDER"]

#: The range of a frequency [Hz] of a controller file (module docstring, Bounds).
FREQUENCY_HZ = (1e-6, 1e9)
#: The range of a quality factor [-].
QUALITY = (1e-6, 1e6)
#: The largest magnitude of any other number (gains, matrix entries).
MAX_NUMBER = 1e15
#: The largest magnitude of a polynomial coefficient of a ``tf`` block.
MAX_COEFFICIENT = 1e100
#: The largest magnitude of the fractional exponent ``lambda`` of the paper's shaping filter.
MAX_LAMBDA = 8.0
#: The most notches, reset-element states or polynomial degree of a block.
MAX_ORDER = 32
_WHY = {MAX_NUMBER: "no physical controller's gain or rate reaches it",
        MAX_COEFFICIENT: "no physical controller's polynomial reaches it",
        MAX_LAMBDA: "a rational fit of order <= 8 follows no steeper fractional lead"}


# -- errors -----------------------------------------------------------------------------------
def join_path(prefix: str, path: str) -> str:
    """``prefix`` and a path below it: ``a`` + ``b.c`` -> ``a.b.c``; ``a`` + ``[1]`` -> ``a[1]``.

    Parameters
    ----------
    prefix, path : str
        The outer path and the path below it (either may be empty).

    Returns
    -------
    str
    """
    if not prefix or not path:
        return prefix or path
    return prefix + path if path.startswith("[") else f"{prefix}.{path}"


class FieldError(Exception):
    """What both spec errors carry: the field's path, the reason and the spec's source.

    Parameters
    ----------
    field : str
        Path of the field (empty: the whole spec).
    reason : str
        What is wrong and what is allowed.
    source : str
        Where the spec comes from, or empty.
    """

    def __init__(self, field: str, reason: str, source: str = "") -> None:
        self.field, self.reason, self.source = field, reason, source
        where = ": ".join(p for p in (source, field) if p)
        super().__init__(f"{where}: {reason}" if where else reason)

    def __reduce__(self):
        return type(self), (self.field, self.reason, self.source)

    def moved(self, prefix: str = "", source: str | None = None):
        """The same error, its field below ``prefix`` (and from ``source``).

        Parameters
        ----------
        prefix : str
            The path the field is below.
        source : str, optional
            The source to name instead of this error's.

        Returns
        -------
        FieldError
            Of the same class.
        """
        return type(self)(join_path(prefix, self.field), self.reason,
                          self.source if source is None else source)


class SpecError(FieldError, ValueError):
    """A controller spec with a missing, unknown or out-of-range field (a ``ValueError``).

    Parameters
    ----------
    field : str
        Path of the field, e.g. ``"tracking.notches[1].q_num"`` (empty: the whole spec).
    reason : str
        What is wrong and what is allowed.
    source : str
        Where the spec comes from (a path), or empty.

    Attributes
    ----------
    field, reason, source : str
        As given; the message is ``"source: field: reason"``.

    Examples
    --------
    >>> from resetlab.paper.spec import SpecError
    >>> str(SpecError("tracking.k_p", "must be finite; got nan", "mine.json"))
    'mine.json: tracking.k_p: must be finite; got nan'
    """


SpecError.__module__ = "resetlab.paper.spec"  # raised and documented under the spec's name


class SpecTypeError(FieldError, TypeError):
    """A controller spec with a value of the wrong type (a ``TypeError``); as :class:`SpecError`.

    Parameters
    ----------
    field : str
        Path of the field.
    reason : str
        What is wrong and what is allowed.
    source : str
        Where the spec comes from, or empty.

    Examples
    --------
    >>> from resetlab.paper.spec import SpecTypeError
    >>> str(SpecTypeError("reset.gamma", "must be a number; got '0'"))
    "reset.gamma: must be a number; got '0'"
    """


@contextmanager
def at_field(prefix: str):
    """Errors raised inside name their field below ``prefix``.

    Parameters
    ----------
    prefix : str
        The path of the object being read.

    Yields
    ------
    None

    Raises
    ------
    SpecError, SpecTypeError
        A field error raised inside, its field moved below ``prefix``.
    """
    try:
        yield
    except FieldError as exc:
        raise exc.moved(prefix) from None


# -- values -----------------------------------------------------------------------------------
def show(value: object) -> str:
    """A value as its JSON reader would recognise it (null, true, false) or its repr.

    Parameters
    ----------
    value : object
        The value.

    Returns
    -------
    str
    """
    if value is None or isinstance(value, bool):
        return {None: "null", True: "true", False: "false"}[value]
    return describe(value)


def _short(x: float) -> str:
    """``1e15``, ``1e-6``, ``1000``: a bound as the docs write it."""
    return f"{x:g}".replace("e+", "e").replace("e-0", "e-").replace("e0", "e")


def _number_text(value: numbers.Real) -> str:
    """A number for a message: its repr, or the head and length of a long integer."""
    if isinstance(value, numbers.Integral) and abs(int(value)) >= 10**20:
        digits = len(str(abs(int(value))))  # below 4300 digits: parse_json reads more as inf
        return f"{str(int(value))[:8]}... (an integer of {digits} digits)"
    return show(value)


def check_number(value: object, name: str, limit: float = MAX_NUMBER) -> float:
    """A finite real number, at most ``limit`` in magnitude.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    limit : float
        The largest magnitude allowed (compared exactly: an integer of 400 digits is
        refused, not converted to a float first).

    Returns
    -------
    float

    Raises
    ------
    SpecTypeError
        If ``value`` is not a real number (booleans included).
    SpecError
        If it is not finite, or above ``limit`` in magnitude.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise SpecTypeError(name, f"must be a number; got {show(value)}")
    if isinstance(value, numbers.Integral):
        big = abs(int(value)) > limit
    else:
        out = float(value)
        if not math.isfinite(out):
            raise SpecError(name, f"must be finite; got {out!r}")
        big = abs(out) > limit
    if big:
        why = _WHY.get(limit, "")
        raise SpecError(name, f"must be at most {_short(limit)} in magnitude"
                              f"{f' ({why})' if why else ''}; got {_number_text(value)}")
    return float(value)


def check_positive(value: object, name: str, unit: str,
                   bounds: tuple[float, float] | None = None) -> float:
    """A finite number > 0, in ``bounds``; a frequency (``unit`` ``"Hz"``) in :data:`FREQUENCY_HZ`.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    unit : str
        Its unit, for the message; ``"Hz"`` bounds it to :data:`FREQUENCY_HZ`.
    bounds : (float, float), optional
        The range ``[low, high]`` allowed; default :data:`FREQUENCY_HZ` for ``"Hz"``, else
        ``(0, MAX_NUMBER]``.

    Returns
    -------
    float

    Raises
    ------
    SpecTypeError, SpecError
        As :func:`check_number`; SpecError if it is not > 0 or outside ``bounds``.
    """
    if bounds is None and unit == "Hz":
        bounds = FREQUENCY_HZ
    low, high = (0.0, MAX_NUMBER) if bounds is None else bounds
    where = f"must be in [{_short(low)}, {_short(high)}] [{unit}] ({_range_why(bounds)})"
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        shown = repr(float(value)) if abs(value) < 1e20 else _number_text(value)
        if value > high:  # compared exactly, an integer of any size too (nan: False)
            raise SpecError(name, f"{where}; got {shown}")
        if value <= 0:
            raise SpecError(name, f"must be > 0 [{unit}]; got {shown}")
    out = check_number(value, name, high)
    if out < low:
        raise SpecError(name, f"{where}; got {out!r}")
    return out


def _range_why(bounds: tuple[float, float] | None) -> str:
    if bounds == FREQUENCY_HZ:
        return "a micro-hertz to a gigahertz: no controller's frequency lies outside"
    if bounds == QUALITY:
        return "no filter's quality factor lies outside"
    return "no physical controller's value lies outside"


def check_above(value: object, name: str, low: float, low_name: str, unit: str) -> float:
    """A finite number above another field's value.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    low : float
        The bound (exclusive).
    low_name : str
        The bound's field, for the message.
    unit : str
        The unit, for the message.

    Returns
    -------
    float

    Raises
    ------
    SpecTypeError, SpecError
        As :func:`check_positive`; SpecError if it is not > ``low``.
    """
    out = check_positive(value, name, unit)
    if out <= low:
        raise SpecError(name, f"must be > {low_name} = {low!r} [{unit}]; got {out!r}")
    return out


def check_integer(value: object, name: str, low: int, high: int) -> int:
    """An integer in ``low..high``.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    low, high : int
        The range (inclusive).

    Returns
    -------
    int

    Raises
    ------
    SpecTypeError
        If ``value`` is not an integer (booleans included).
    SpecError
        If it is out of range.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise SpecTypeError(name, f"must be an integer {low}..{high}; got {show(value)}")
    if not low <= int(value) <= high:
        raise SpecError(name, f"must be an integer {low}..{high}; got {_number_text(value)}")
    return int(value)


def check_string(value: object, name: str, nonempty: bool = False) -> str:
    """A string.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    nonempty : bool
        Refuse an empty or blank string.

    Returns
    -------
    str

    Raises
    ------
    SpecTypeError
        If ``value`` is not a string.
    SpecError
        If ``nonempty`` and it is blank.
    """
    if not isinstance(value, str):
        raise SpecTypeError(name, f"must be a string; got {show(value)}")
    if nonempty and not value.strip():
        raise SpecError(name, "must be a non-empty string; got ''")
    return value


def check_list(value: object, name: str, what: str, max_items: int | None = None) -> Sequence:
    """A list (any sequence but a string), of at most ``max_items`` items.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    what : str
        What its items are, for the message.
    max_items : int, optional
        The most items allowed (checked before any item is read).

    Returns
    -------
    Sequence

    Raises
    ------
    SpecTypeError
        If ``value`` is not a sequence, or is a string.
    SpecError
        If it holds more than ``max_items`` items.
    """
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise SpecTypeError(name, f"must be a list of {what}; got {show(value)}")
    if max_items is not None and len(value) > max_items:
        raise SpecError(name, f"holds {len(value)} items; at most {max_items} {what} are "
                              f"allowed (no hand-made controller has more)")
    return value


def check_vector(value: object, name: str, size: int | None = None,
                 limit: float = MAX_NUMBER, max_items: int = MAX_ORDER
                 ) -> tuple[float, ...]:
    """A list of finite numbers, of ``size`` items if given.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    size : int, optional
        The length it must have.
    limit : float
        The largest magnitude of an item.
    max_items : int
        The most items allowed.

    Returns
    -------
    tuple of float

    Raises
    ------
    SpecTypeError, SpecError
        As :func:`check_number` for an item; SpecError for another length or more than
        ``max_items`` items.
    """
    items = check_list(value, name, "numbers", max(max_items, size or 0))
    out = tuple(check_number(v, f"{name}[{i}]", limit) for i, v in enumerate(items))
    if size is not None and len(out) != size:
        raise SpecError(name, f"must hold {size} numbers (one per state of A_R); got {len(out)}")
    return out


def check_matrix(value: object, name: str, size: int | None = None
                 ) -> tuple[tuple[float, ...], ...]:
    """A square matrix of finite numbers (a list of rows), ``size x size`` if given.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    size : int, optional
        The order it must have.

    Returns
    -------
    tuple of tuple of float

    Raises
    ------
    SpecTypeError, SpecError
        As :func:`check_vector` for a row; SpecError if it is not square, of another order,
        or of more than :data:`MAX_ORDER` rows.
    """
    rows = tuple(check_vector(r, f"{name}[{i}]") for i, r in enumerate(
        check_list(value, name, "rows (lists of numbers)", MAX_ORDER)))
    n = len(rows) if size is None else size
    if n == 0 or len(rows) != n or any(len(r) != n for r in rows):
        shape = f"rows of lengths {[len(r) for r in rows]}"
        want = "square, n x n with n >= 1" if size is None else f"{n} x {n} to match A_R"
        raise SpecError(name, f"must be {want}; got {shape}")
    return rows


def check_instance(value: object, name: str, kinds: tuple, allow_none: bool) -> Any:
    """An object of one of ``kinds`` (or None where allowed), for a block built in Python.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    kinds : tuple of type
        The allowed classes.
    allow_none : bool
        Accept None.

    Returns
    -------
    object
        ``value``.

    Raises
    ------
    SpecTypeError
        If ``value`` is of another class.
    """
    if value is None and allow_none:
        return None
    if not isinstance(value, kinds):
        allowed = " or ".join([k.__name__ for k in kinds] + (["None"] if allow_none else []))
        raise SpecTypeError(name, f"must be {allowed}; got {type(value).__name__} "
                                  f"(JSON data goes through load_spec)")
    return value


def set_fields(obj: object, **values: object) -> None:
    """Set the checked fields of a frozen dataclass in its ``__post_init__``.

    Parameters
    ----------
    obj : object
        The dataclass instance.
    **values : object
        ``field -> value``.
    """
    for key, value in values.items():
        object.__setattr__(obj, key, value)


def plain(value: object) -> object:
    """Dataclass values as JSON data: tuples as lists, blocks as their objects.

    Parameters
    ----------
    value : object
        A field's value.

    Returns
    -------
    object
        Lists, dicts and scalars.
    """
    if isinstance(value, tuple):
        return [plain(v) for v in value]
    if hasattr(value, "to_dict"):
        return value.to_dict()
    return value


SpecTypeError.__module__ = "resetlab.paper.spec"
