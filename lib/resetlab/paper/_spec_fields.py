"""The controller files' JSON Schema, checked with jsonschema, and the errors naming a field.

Shared by the blocks and the reader of :mod:`resetlab.paper.spec` (an underscore module
made for sharing). The schema, ``data/schema/controller.schema.json`` (package data, JSON
Schema draft 2020-12, ``$id`` ``urn:resetlab:schema:resetlab.controller/1``), is the one
statement of what a field may hold: its type, its range, whether it is required, and what
it means in which unit. :func:`validate` checks a file's data, or one block's, against it
with jsonschema (the schema loaded once, jsonschema imported on first use:
:func:`resetlab._extras.require` names the ``paper`` extra when it is missing), and turns
the most relevant error into a :class:`SpecError` or :class:`SpecTypeError` that names the
field by its path (``tracking.notches[1].q_num``), the value and what is allowed.

**One error, the most relevant.** Of all the errors jsonschema finds,
:func:`jsonschema.exceptions.best_match` picks one with :func:`relevance` as its key: the
shallowest (the one that says the most is wrong), and at one depth a rule on the object as
a whole (a CgLp given both by corners and by phase lead), then an unknown field, then a
missing one (a misspelt name explains both), then a wrong type, then a wrong value. One,
because the exceptions carry one field, and because a misspelt block makes every field below
it an error too.

**The messages** are written from the schema rather than taken from jsonschema's (which
name neither the path nor the unit): the allowed range from ``minimum``/``maximum`` (a unit
from the field's suffix, ``_hz``: Hz), the reason for a bound from the description of the
kind of value it is (``$defs/frequency_hz``: "a micro-hertz to a gigahertz: no controller's
frequency lies outside"), the fields allowed in an object from its ``properties``, and for
an unknown field the nearest known one. The nearest is found by hand before
:func:`difflib.get_close_matches` is asked, because edit distance misses the slips this
format invites: a wrong unit suffix (``f_i_rad``, ``f_i`` for ``f_i_hz``), an angular
frequency (``omega_lpf`` for ``f_lpf_hz``) and ``lam`` for ``lambda``.

**Numbers.** The validator is draft 2020-12's with a type checker in which a number is a
finite real (never a boolean, as in the schema), an array a list or a tuple and an object
any mapping: JSON has no NaN or infinity, but Python's :mod:`json` reads ``NaN``,
``Infinity`` and ``1e999`` as such, and a block built in Python holds tuples. A non-finite
number is a :class:`SpecError` ("must be finite"), any other wrong type a
:class:`SpecTypeError`. An integer is one in JSON Schema's sense: ``2.0`` is the integer 2.

**What stays in Python** (in :mod:`resetlab.paper.spec`, after the schema), because JSON
Schema has no way to compare one field with another nor to solve for a pole:

- relations between fields: ``f_f_hz > f_l_hz`` (a CgLp by corners), ``f_H_hz > f_L_hz``
  (the paper's shaping filter), a ``tf`` block proper (``deg num <= deg den``, leading
  zeros of ``num`` not counted), a reset element's shapes (``A_R`` square, ``A_rho`` of
  its order and diagonal, ``B_R`` and ``C_R`` of as many entries); a notch has none (its
  two quality factors are free);
- physics: a phase lead that some CgLp reaches (:func:`resetlab.design_cglp` solves for
  ``omega_f``), a stable ``tf`` shaping filter (its poles); and, when a loop is built, the
  plant's DC gain for the NRC and the rational fit of the paper's shaping filter;
- what precedes the data: the file's size, UTF-8 and nesting (:mod:`resetlab._files`), a
  key given twice in one object (the parser's hook: a schema sees the parsed object), and
  the schema version, checked first so that a file of another version is named as such
  rather than validated against this one;
- a block built in Python holding blocks of the right classes (:func:`check_instance`).

**Cost.** jsonschema takes some 50 us a field. The validators are made once, from the
schema with its references resolved (looking them up was half the time), and a block
built in Python is checked against its own definition alone, the blocks it holds having
been checked when they were built: the controller of a design point (five blocks, as
:mod:`resetlab.paper.design_space` builds it) takes about 1.3 ms, against 0.3 ms with the
hand-written checks this module held before, beside the 80-160 ms of the point's
evaluation.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
from collections.abc import Mapping, Sequence
from contextlib import contextmanager
from functools import lru_cache
from importlib import resources
from typing import Any

from .._extras import require
from .._validate import describe

__all__ = ["FieldError", "SpecError", "SpecTypeError", "SCHEMA_FILE", "validate", "relevance",
           "join_path", "at_field", "show", "check_instance", "set_fields", "plain"]

#: The schema inside the package :mod:`resetlab.paper`.
SCHEMA_FILE = "data/schema/controller.schema.json"
#: Precedence of the errors at one depth (:func:`relevance`): higher first.
_PRECEDENCE = {"not": 5, "additionalProperties": 4, "required": 3, "type": 2}
_UNITS = {"_hz": "Hz", "_deg": "deg", "_db": "dB"}
_UNIT_SUFFIXES = ("_rad_per_s", "_rad_s", "_rads", "_rad", "_khz", "_hz", "_deg", "_db", "_s")
_STEM_ALIASES = {"phi_l": "phase_lead", "phi": "phase_lead", "lam": "lambda"}
_UNIT_NOTE = {"_hz": "frequencies are given in Hz, the unit in the name",
              "_deg": "angles are given in degrees, the unit in the name"}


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


SpecTypeError.__module__ = "resetlab.paper.spec"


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


# -- the schema and its validator -------------------------------------------------------------
def _is_real(value: object) -> bool:
    if type(value) in (float, int):  # the usual case, without the abstract class's check
        return True
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_number(checker: object, value: object) -> bool:
    """JSON Schema's number, in Python: a finite real (a boolean is none)."""
    return _is_real(value) and (isinstance(value, numbers.Integral) or math.isfinite(value))


def _is_integer(checker: object, value: object) -> bool:
    """JSON Schema's integer: an integer, or a float without a fractional part."""
    if not _is_real(value):
        return False
    return isinstance(value, numbers.Integral) or (isinstance(value, float) and value.is_integer())


#: Keywords whose meaning depends on each other within one schema object (draft 2020-12):
#: ``items`` applies only to the elements after ``prefixItems``, ``additionalProperties`` to
#: the properties the other two do not name, ``then``/``else`` to ``if``. A definition is not
#: merged into a referring schema that holds one keyword of a group while it holds another.
_INTERACTING = (frozenset({"prefixItems", "items"}),
                frozenset({"properties", "patternProperties", "additionalProperties"}),
                frozenset({"if", "then", "else"}))


def _interacting(a: Mapping, b: Mapping) -> bool:
    """Whether merging ``b`` into ``a`` would change what a keyword of either applies to."""
    return any(group & a.keys() and group & b.keys() for group in _INTERACTING)


def _resolved(node: object, defs: Mapping, blocks: frozenset) -> object:
    """``node`` with each ``$ref`` replaced by the definition it names, a reference to one of
    ``blocks`` by ``true``.

    The definition's keywords are merged into the referring schema (its annotations, which
    hold the bound's reason, in place of the field's), or where a keyword is in both,
    added as ``allOf`` (what a reference beside other keywords means): a level less to
    descend per field.
    """
    if isinstance(node, list):
        return [_resolved(n, defs, blocks) for n in node]
    if not isinstance(node, dict):
        return node
    out = {k: _resolved(v, defs, blocks) for k, v in node.items() if k != "$ref"}
    if "$ref" in node and node["$ref"].removeprefix("#/$defs/") not in blocks:
        target = _resolved(defs[node["$ref"].removeprefix("#/$defs/")], defs, blocks)
        if (out.keys() & target.keys()) - {"description", "title"} or _interacting(out, target):
            out["allOf"] = [*out.get("allOf", []), target]
        else:
            out = {k: v for k, v in out.items() if k not in ("description", "title")} | target
    if out.get("then") == {} and "else" not in out:  # a condition on a block left out
        del out["if"], out["then"]
    if "allOf" in out:
        out["allOf"] = [a for a in out["allOf"] if a]
        if not out["allOf"]:
            del out["allOf"]
    return out


@lru_cache(maxsize=None)
def _validator(definition: str, deep: bool):
    """The validator of the whole file (``""``) or of ``$defs/<definition>``, made once.

    Its schema is the file's with the references resolved (the schema has no cycles; looking
    them up is half of jsonschema's time); with ``deep`` false a block held by the block is
    not checked again (a block built in Python holds blocks checked when they were built).
    """
    jsonschema = require("jsonschema", "paper", "resetlab.paper.spec checks controller files "
                                                "against their JSON Schema with jsonschema")
    base = jsonschema.Draft202012Validator
    types = base.TYPE_CHECKER.redefine_many({
        "number": _is_number, "integer": _is_integer,
        "array": lambda checker, v: isinstance(v, list | tuple),
        "object": lambda checker, v: isinstance(v, Mapping)})
    cls = jsonschema.validators.extend(base, type_checker=types)
    text = resources.files("resetlab.paper").joinpath(SCHEMA_FILE).read_text(encoding="utf-8")
    schema = json.loads(text)
    defs = schema.pop("$defs")
    blocks = frozenset(() if deep else (k for k, d in defs.items() if d.get("type") == "object"))
    root = defs[definition] if definition else schema
    return cls(_resolved(root, defs, blocks)), jsonschema.exceptions.best_match


def relevance(error: Any) -> tuple[int, int]:
    """The key by which :func:`validate` ranks jsonschema's errors (the larger the first).

    Parameters
    ----------
    error : jsonschema.ValidationError
        An error.

    Returns
    -------
    tuple of int
        ``(-depth, precedence)``: the shallowest first, and at one depth a rule on the
        object as a whole (``not``), then an unknown field, then a missing one, then a wrong
        type, then any other.
    """
    return -len(error.path), _PRECEDENCE.get(error.validator, 0)


def validate(data: object, definition: str = "", deep: bool = True) -> None:
    """Check JSON data against the controller schema (or one of its ``$defs``).

    Parameters
    ----------
    data : object
        The parsed file (or a block's JSON object).
    definition : str
        ``""``: the whole file; else the name of the block's definition (``"notch"``).
    deep : bool
        Check the blocks ``data`` holds too; False: their objects only as far as the
        block's own definition states (their ``type``), for a block built in Python, whose
        blocks were checked when they were built.

    Raises
    ------
    SpecTypeError
        For a value of the wrong type (the most relevant error, :func:`relevance`).
    SpecError
        For any other error: a missing or unknown field, a value out of range, a number
        not finite.
    ImportError
        If jsonschema (the ``paper`` extra) is not installed.

    Examples
    --------
    >>> from resetlab.paper._spec_fields import validate
    >>> validate({"f_hz": 1000.0, "q_num": -1.0, "q_den": 0.7}, "notch")
    Traceback (most recent call last):
    ...
    resetlab.paper.spec.SpecError: q_num: must be in [1e-6, 1e6] (no filter's quality ...
    """
    validator, best_match = _validator(definition, deep)
    error = best_match(validator.iter_errors(data), key=relevance)
    if error is not None:
        raise _field_error(error)


# -- the messages -----------------------------------------------------------------------------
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


def _path(parts: Sequence[str | int]) -> str:
    out = ""
    for p in parts:
        out = f"{out}[{p}]" if isinstance(p, int) else join_path(out, str(p))
    return out


def _short(x: float) -> str:
    """``1e15``, ``1e-6``, ``1000``: a bound as the docs write it."""
    return f"{x:g}".replace("e+", "e").replace("e-0", "e-").replace("e0", "e")


def _number(value: object, schema: Mapping) -> str:
    """A number for a message: its repr (as a float but in an integer's field), or the head
    and length of a long integer."""
    if isinstance(value, numbers.Integral) and abs(int(value)) >= 10**20:
        digits = len(str(abs(int(value))))  # below 4300 digits: parse_json reads more as inf
        return f"{str(int(value))[:8]}... (an integer of {digits} digits)"
    if isinstance(value, numbers.Real) and schema.get("type") != "integer":
        return repr(float(value))
    return show(value)


def _why(schema: Mapping) -> str:
    return f" ({schema['description']})" if "description" in schema else ""


def _noun(schema: Mapping) -> str:
    """What a value of ``schema``'s type is: ``a number``, ``an object {...} or null``."""
    kinds = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
    words = {"number": "a number", "null": "null", "object": "an object {...}",
             "boolean": "true or false", "string": schema.get("title", "a string"),
             "array": "a list" + (f" of {schema['title']}" if "title" in schema else ""),
             "integer": "an integer" + (f" {schema['minimum']}..{schema['maximum']}"
                                        if {"minimum", "maximum"} <= schema.keys() else "")}
    return " or ".join(words[k] for k in kinds)


def _range(schema: Mapping, field: str) -> str:
    """The allowed range of a number: ``in (0, 1e15] [Hz] (why)``, ``an integer 1..8``."""
    low, high = schema.get("exclusiveMinimum", schema.get("minimum")), schema.get("maximum")
    if schema.get("type") == "integer":
        return f"an integer {low}..{high}"
    if low == -high and "minimum" in schema:
        text = f"at most {_short(high)} in magnitude"
    else:
        text = f"in {'(' if 'exclusiveMinimum' in schema else '['}{_short(low)}, {_short(high)}]"
    unit = next((u for sfx, u in _UNITS.items() if field.endswith(sfx)), "")
    return f"{text}{f' [{unit}]' if unit else ''}{_why(schema)}"


def _stem(key: str) -> str:
    """A field name without its unit suffix, lower case, ``omega_``/``w_`` read as ``f_``."""
    s = key.lower()
    for suffix in _UNIT_SUFFIXES:
        if s.endswith(suffix) and len(s) > len(suffix):
            s = s[: -len(suffix)]
            break
    for prefix in ("omega_", "w_"):
        if s.startswith(prefix):
            s = "f_" + s[len(prefix):]
    return _STEM_ALIASES.get(s, s)


def _hint(key: str, known: Sequence[str]) -> str:
    """`` (did you mean 'f_i_hz'? ...)`` for an unknown field, or nothing."""
    for name in known:
        if _stem(name) == _stem(key):
            note = next((n for sfx, n in _UNIT_NOTE.items() if name.endswith(sfx)), "")
            return f" (did you mean {name!r}?{' ' + note if note else ''})"
    close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _where(path: str, schema: Mapping) -> str:
    if not path:
        return "a controller spec"
    return f"{path}, {schema['title']}" if "title" in schema else path


def _field_error(error: Any) -> FieldError:
    """A jsonschema error as the spec error that names its field, value and what is allowed."""
    path, kind, value, schema = _path(error.path), error.validator, error.instance, error.schema
    field = next((p for p in reversed(error.path) if isinstance(p, str)), "")
    if kind == "type":
        if _is_real(value) and not _is_number(None, value):  # nan or inf
            return SpecError(path, f"must be finite; got {value!r}")
        return SpecTypeError(path, f"must be {_noun(schema)}; got {show(value)}")
    if kind == "additionalProperties":
        known = list(schema["properties"])
        key = str(next(k for k in value if k not in known))
        return SpecError(join_path(path, key), f"unknown field{_hint(key, known)}; allowed in "
                                               f"{_where(path, schema)}: {', '.join(known)}")
    if kind == "required":
        key = next(k for k in error.validator_value if k not in value)
        field = schema["properties"].get(key, {})
        kinds = (f"; one of {', '.join(map(repr, field['enum']))}" if "enum" in field else
                 f"; {key!r} is {show(field['const'])}" if "const" in field else "")
        return SpecError(join_path(path, key), f"missing (required in {_where(path, schema)}: "
                                               f"{', '.join(error.validator_value)}{kinds})")
    if kind in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        reason = f"must be {_range(schema, field)}"
    elif kind == "const":
        reason = f"must be {show(error.validator_value)}{_why(schema)}"
    elif kind == "enum":
        reason = f"must be one of {', '.join(map(repr, error.validator_value))}"
    elif kind == "not" and "const" in error.validator_value:
        reason = f"must not be {show(error.validator_value['const'])}{_why(error.validator_value)}"
    elif kind == "not" and isinstance(value, Mapping):  # a rule on the object's fields
        return SpecError(path, f"{error.validator_value['description']}; got fields "
                               f"{', '.join(map(str, value))}")
    elif kind == "maxItems":
        return SpecError(path, f"holds {len(value)} items; at most {error.validator_value} "
                               f"{schema.get('title', 'items')} are allowed")
    elif kind == "minItems":
        n = error.validator_value
        reason = f"must hold at least {n} {schema.get('title', 'items')}" if n > 1 else \
            "must not be empty"
    elif kind == "pattern":
        reason = f"must be {schema.get('title', f'a string matching {error.validator_value!r}')}"
    else:  # a keyword the schema does not use today: jsonschema's own words
        return SpecError(path, error.message)
    shown = _number(value, schema) if isinstance(value, numbers.Number) else show(value)
    return SpecError(path, f"{reason}; got {shown}")


# -- blocks built in Python -------------------------------------------------------------------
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
    """Dataclass values as JSON data: tuples and lists as lists, blocks as their objects.

    Parameters
    ----------
    value : object
        A field's value.

    Returns
    -------
    object
        Lists, dicts and scalars.
    """
    if isinstance(value, tuple | list):
        return [plain(v) for v in value]
    if hasattr(value, "to_dict"):
        return value.to_dict()
    return value
