"""The field checks of controller files: their errors and value validators.

Shared by the blocks and the reader of :mod:`resetlab.paper.spec` (an underscore module
made for sharing): every check names the field by its path (``tracking.notches[1].q_num``),
the value as its JSON reader would write it, and what is allowed. Hand-written because the
messages name a misspelt field's nearest known name and a wrong unit suffix, which the
JSON Schema validators available do not.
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
           "plain"]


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


def check_number(value: object, name: str) -> float:
    """A finite real number.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.

    Returns
    -------
    float

    Raises
    ------
    SpecTypeError
        If ``value`` is not a real number (booleans included).
    SpecError
        If it is not finite.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise SpecTypeError(name, f"must be a number; got {show(value)}")
    out = float(value)
    if not math.isfinite(out):
        raise SpecError(name, f"must be finite; got {out!r}")
    return out


def check_positive(value: object, name: str, unit: str) -> float:
    """A finite number > 0.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    unit : str
        Its unit, for the message.

    Returns
    -------
    float

    Raises
    ------
    SpecTypeError, SpecError
        As :func:`check_number`; SpecError if it is not > 0.
    """
    out = check_number(value, name)
    if out <= 0:
        raise SpecError(name, f"must be > 0 [{unit}]; got {out!r}")
    return out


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
        raise SpecError(name, f"must be an integer {low}..{high}; got {int(value)!r}")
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


def check_list(value: object, name: str, what: str) -> Sequence:
    """A list (any sequence but a string).

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    what : str
        What its items are, for the message.

    Returns
    -------
    Sequence

    Raises
    ------
    SpecTypeError
        If ``value`` is not a sequence, or is a string.
    """
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise SpecTypeError(name, f"must be a list of {what}; got {show(value)}")
    return value


def check_vector(value: object, name: str, size: int | None = None) -> tuple[float, ...]:
    """A list of finite numbers, of ``size`` items if given.

    Parameters
    ----------
    value : object
        The value read.
    name : str
        The field's path, for the message.
    size : int, optional
        The length it must have.

    Returns
    -------
    tuple of float

    Raises
    ------
    SpecTypeError, SpecError
        As :func:`check_number` for an item; SpecError for another length.
    """
    items = check_list(value, name, "numbers")
    out = tuple(check_number(v, f"{name}[{i}]") for i, v in enumerate(items))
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
        As :func:`check_vector` for a row; SpecError if it is not square or of another order.
    """
    rows = tuple(check_vector(r, f"{name}[{i}]")
                 for i, r in enumerate(check_list(value, name, "rows (lists of numbers)")))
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
