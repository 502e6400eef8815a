"""Run a notebook of the suite with papermill, checking its parameters first.

``python -m resetlab.paper.runner STEM [-p NAME VALUE ...] [--out-dir DIR]``
executes ``notebooks/STEM.ipynb`` into ``DIR/notebooks/STEM.ipynb``, with
``out_dir`` set to ``DIR`` so that the notebook's results and figures land
beside it. ``DIR`` defaults to ``build/runs/STEM``: a run with other
parameters never writes into the results that ``make all`` compares.

What papermill does not do, the runner does:

- **Parameters are checked** before the kernel starts: a name the notebook
  does not define, a value of another type than the declared one (the type of
  the default, or the annotation ``name: list[float] | None = None`` for a
  parameter whose default is None), a value outside what the parameter allows,
  lists that must have equal lengths, and a parameter that has no effect with
  the others given (``-p gamma 0.9`` without a custom design) are refused with
  one line naming the parameter, the value and what is allowed.
- **What a value may be is declared once, in the parameters cell**, beside the
  default it constrains, as a comment ``allowed(...)`` on the assignment's line
  (or on a comment line directly above it, when the line would be too long)::

      n_points = 2000  # grid points; allowed(min=2, max=100_000)
      f_max_hz = 10000.0  # allowed(above="f_min_hz", max=1e6)
      stage_model = "hysteresis"  # allowed(choices=("hysteresis", "linear"))
      cases = [6, 7]  # allowed(length=(1, 2), unique=True, item=allowed(choices=(6, 7)))

  The keywords (literals only; :class:`Allowed` holds them): ``min``/``max``
  (inclusive) and ``above``/``below`` (exclusive) bounds of a number, a bound
  naming another parameter of the notebook (its given or default value);
  ``choices``; for a list ``length`` (``n`` or ``(lo, hi)``), ``unique``,
  ``increasing`` and ``item=allowed(...)`` for each item; for a string
  ``pattern`` (a regular expression the whole string matches, ``what`` saying
  it in words), ``path=True`` (any path), ``file=True`` or ``folder=True``
  (``""``, the notebook's own default, or an existing file or folder, a relative
  path taken from the checkout, where the kernel runs: a missing input is refused
  before the kernel starts). A float, and every float of a list,
  must also be finite. The cell, not the notebook's metadata, holds them: the
  range is read where the default is written and changed with it (a default
  outside its own range fails the tests), Jupyter shows it to whoever edits the
  cell, and a comment needs no editor that shows metadata; the kernel ignores
  it (papermill injects its values in a cell of its own, after this one).
- **Rules between parameters** are declared in the notebook's metadata,
  ``metadata.resetlab.parameters``: ``{"together": [[names...]],
  "same_length": [[names...]], "requires": {name: [names...]}}`` (all or none
  of a group, lists of one length; the lists of a ``same_length`` group that
  are given (or default) must have one length; a name only acts when its
  requirements are given).
- **The stem and the output folder are checked**: a stem that is not the name
  of a notebook of ``notebooks/`` (a path, ``../x``) is refused with the list
  of stems, and so is an output folder inside the checkout's sources
  (:data:`SOURCE_FOLDERS`, or the checkout itself); ``build/`` and anything
  outside the checkout are fine.
- **An interrupted or failed run leaves no executed notebook.** The notebook
  is executed into a hidden temporary file beside the target and renamed only
  when every cell ran; so the executed notebook, the stamp of ``make all``,
  means "this notebook ran to the end". A failed run is kept as
  ``STEM.failed.ipynb`` for reading, and the error is printed in one line
  (for a mismatch with the paper: the failing rows with the paper's and our
  values). Ctrl-C ends the run with one line and exit code 130.
- **The kernel talks over IPC** (a socket file in a temporary folder), not
  TCP: nothing is exposed on the network, and the kernel's "running over
  TCP without encryption" warning does not appear.

The suite's commands (this runner, :mod:`~resetlab.paper.compare`,
:mod:`~resetlab.paper.report`, :mod:`~resetlab.paper.scorecard_cli`) answer a
user error (a bad argument or option, a missing or unreadable file, no checkout,
an extra not installed: papermill and nbformat come with ``pip install
'resetlab[paper]'``) in one line ``<command>: error: <message>`` on stderr with exit
code 2, through :func:`run_command` and :class:`CommandParser`; any other exception is a
bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import copy
import io
import logging
import math
import os
import re
import shutil
import sys
import tempfile
import tokenize
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from .._extras import MissingExtraError, require
from .results import build_dir, find_root

__all__ = ["ParameterError", "NotebookFailed", "UsageError", "Allowed", "SOURCE_FOLDERS",
           "notebook_stems", "notebook_path", "declared_parameters", "allowed_values",
           "parameter_rules", "check_parameters", "check_out_dir", "run_notebook",
           "CommandParser", "checking_arguments", "run_command", "main"]

#: The checkout's folders of sources: no run writes into them (nor into the checkout itself).
SOURCE_FOLDERS = ("lib", "notebooks", "expected", "tests", "designs", "docs", "benchmarks",
                  ".git")

PROG = "python -m resetlab.paper.runner"


class ParameterError(ValueError):
    """A notebook parameter is unknown, of the wrong type or value, or inconsistent with others."""


class UsageError(ValueError):
    """A command-line argument a command refuses: one line on stderr, exit code 2."""


class NotebookFailed(RuntimeError):
    """A cell of the notebook raised; ``kept`` is the partly executed copy kept for reading.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    ename : str
        The name of the exception the cell raised.
    evalue : str
        Its message.
    kept : pathlib.Path or None
        The partly executed copy (None if none was written).
    """

    def __init__(self, stem: str, ename: str, evalue: str, kept: Path | None) -> None:
        self.stem, self.ename, self.evalue, self.kept = stem, ename, evalue, kept
        where = f" (executed copy: {kept})" if kept else ""
        super().__init__(f"notebook {stem!r} failed: {ename}: {evalue}{where}")


# -- the notebooks -------------------------------------------------------------------------------
def notebook_stems(root: Path | str | None = None) -> list[str]:
    """The stems of the notebooks of ``<root>/notebooks/``, sorted.

    Parameters
    ----------
    root : pathlib.Path or str, optional
        The checkout (default: :func:`~resetlab.paper.results.find_root`'s).

    Returns
    -------
    list of str
        One stem per ``*.ipynb`` file.

    Raises
    ------
    FileNotFoundError
        If no checkout is found.
    """
    return sorted(p.stem for p in (find_root(root) / "notebooks").glob("*.ipynb") if p.is_file())


def notebook_path(stem: str, root: Path | str | None = None) -> Path:
    """``<root>/notebooks/<stem>.ipynb``; raises if there is no such notebook.

    Parameters
    ----------
    stem : str
        The notebook's stem: the name of a notebook of ``notebooks/`` without ``.ipynb``
        (never a path).
    root : pathlib.Path or str, optional
        The checkout (default: :func:`~resetlab.paper.results.find_root`'s).

    Returns
    -------
    pathlib.Path
        The notebook's file.

    Raises
    ------
    ParameterError
        If ``stem`` is not a string naming a notebook of ``notebooks/`` (the message lists
        the known stems).
    FileNotFoundError
        If no checkout is found.
    """
    folder = find_root(root) / "notebooks"
    known = notebook_stems(root)
    if not isinstance(stem, str) or stem not in known:
        raise ParameterError(f"stem must name a notebook in {folder}; got {stem!r}; "
                             f"known: {known}")
    return folder / f"{stem}.ipynb"


_CACHE: dict[tuple[str, str], tuple[tuple[int, int], Any]] = {}


def _cached(what: str, stem: str, make: Callable[[], Any]) -> Any:
    """``make()``, once per version of the notebook's file (its mtime and size)."""
    path = notebook_path(stem)
    stat = path.stat()
    key, version = (what, str(path)), (stat.st_mtime_ns, stat.st_size)
    if key not in _CACHE or _CACHE[key][0] != version:
        _CACHE[key] = (version, make())
    return _CACHE[key][1]


def _read(stem: str):
    """The notebook, parsed."""
    nbformat = require("nbformat", "paper", "resetlab.paper.runner reads the notebooks with "
                       "nbformat")
    return _cached("notebook", stem, lambda: nbformat.read(notebook_path(stem), as_version=4))


_TYPES: dict[str, Any] = {"float": float, "int": int, "bool": bool, "str": str, "list": list,
                          "None": type(None)}


def _annotation(node: ast.expr, stem: str, name: str) -> tuple:
    """``(type, element type)`` alternatives of a parameter annotation (a small subset)."""
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitOr):
        return _annotation(node.left, stem, name) + _annotation(node.right, stem, name)
    if isinstance(node, ast.Constant) and node.value is None:
        return ((type(None), None),)
    if isinstance(node, ast.Name) and node.id in _TYPES:
        return ((_TYPES[node.id], None),)
    if (isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name)
            and node.value.id == "list"):
        inner = _annotation(node.slice, stem, name)
        return ((list, inner),)
    raise ParameterError(f"notebook {stem!r}: parameter {name!r} has an annotation the runner "
                         f"does not read: {ast.unparse(node)!r}")


def declared_parameters(stem: str) -> dict[str, Any]:
    """Names and default values of the notebook's ``parameters`` cell.

    Parameters
    ----------
    stem : str
        The notebook's stem.

    Returns
    -------
    dict
        ``{name: default}`` in the cell's order.

    Raises
    ------
    ParameterError
        If there is no such notebook, or an annotation is one the runner does not read.
    ValueError
        If the notebook has not exactly one ``parameters`` cell, the cell holds anything but
        plain (optionally annotated) assignments of literals, a parameter defaults to None
        without an annotation, or an ``allowed(...)`` comment is malformed.
    """
    return {k: copy.deepcopy(v) for k, (v, _, _) in _declared(stem).items()}


def allowed_values(stem: str) -> dict[str, Allowed]:
    """What each parameter of the notebook allows: its ``allowed(...)`` comment.

    Parameters
    ----------
    stem : str
        The notebook's stem.

    Returns
    -------
    dict of str to Allowed
        ``{name: allowed}`` for the parameters that declare one, in the cell's order (a
        bool needs none: its type says it all).

    Raises
    ------
    ParameterError, ValueError
        As :func:`declared_parameters`.
    """
    return {k: a for k, (_, _, a) in _declared(stem).items() if a is not None}


def _declared(stem: str) -> dict[str, tuple[Any, tuple, Allowed | None]]:
    """``{name: (default, kinds, allowed)}`` (read once per version of the notebook: the
    defaults are shared, never to be changed)."""
    return _cached("declared", stem, lambda: _parse_cell(stem))


def _parse_cell(stem: str) -> dict[str, tuple[Any, tuple, Allowed | None]]:
    nb = _read(stem)
    cells = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise ValueError(f"notebook {stem!r} must have exactly one 'parameters' cell")
    source = cells[0].source
    comments = _comments(source)
    lines = source.splitlines()
    out: dict[str, tuple[Any, tuple, Allowed | None]] = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(
                node.targets[0], ast.Name):
            name, default = node.targets[0].id, ast.literal_eval(node.value)
            kinds = None
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value:
            name, default = node.target.id, ast.literal_eval(node.value)
            kinds = _annotation(node.annotation, stem, node.target.id)
        else:
            raise ValueError(f"notebook {stem!r}: parameters cell must hold plain assignments")
        if kinds is None:
            if default is None:
                raise ValueError(f"notebook {stem!r}: parameter {name!r} defaults to None and "
                                 "needs an annotation saying what it takes")
            kinds = ((type(default), _element(default)),)
        out[name] = (default, kinds, None)
        where = f"notebook {stem!r}: parameter {name!r}"
        clauses = [comments[i] for i in range(node.lineno, node.end_lineno + 1)
                   if "allowed(" in comments.get(i, "")]
        above = node.lineno - 1  # the comment lines directly above the assignment
        while above >= 1 and lines[above - 1].lstrip().startswith("#"):
            if "allowed(" in comments.get(above, ""):
                clauses.append(comments[above])
            above -= 1
        if len(clauses) > 1:
            raise ValueError(f"{where} has {len(clauses)} allowed(...) comments; give one")
        if clauses:
            allowed = _parse_allowed(clauses[0], where)
            _fits(allowed, _base(kinds), where)
            out[name] = (default, kinds, allowed)
    for name, (_, _, allowed) in out.items():
        for ref in allowed.references() if allowed else ():
            if ref not in out or _base(out[ref][1])[0] not in (int, float):
                raise ValueError(f"notebook {stem!r}: parameter {name!r}: allowed(...) names "
                                 f"{ref!r}, which is not a number parameter of the notebook")
    return out


def _element(default: Any) -> tuple | None:
    if isinstance(default, list) and default:
        return ((type(default[0]), _element(default[0])),)
    return None


def _base(kinds: tuple) -> tuple:
    """The ``(type, element type)`` alternative that is not None (None if there is none)."""
    return next((k for k in kinds if k[0] is not type(None)), (type(None), None))


# -- what a value may be: allowed(...) -----------------------------------------------------------
@dataclass(frozen=True)
class Allowed:
    """What a notebook parameter allows (or, as ``item``, each item of a list parameter).

    Written in the parameters cell as a comment ``allowed(min=2, max=100_000)`` beside the
    default (see the module's docstring). A float (and every float of a list) must also be
    finite, declared or not.

    Attributes
    ----------
    min, max : int or float or str, optional
        Inclusive bounds of a number; a str names another number parameter of the
        notebook, whose given (else default) value is the bound.
    above, below : int or float or str, optional
        Exclusive bounds, as ``min`` and ``max``.
    choices : tuple, optional
        The values allowed.
    length : tuple of (int, int), optional
        The inclusive range of a list's length (``allowed(length=2)`` is ``(2, 2)``).
    unique : bool
        A list's items are distinct.
    increasing : bool
        A list's items are strictly increasing.
    item : Allowed, optional
        What each item of a list allows.
    pattern : str, optional
        A regular expression the whole string matches.
    what : str, optional
        ``pattern`` in words, for the messages.
    path : bool
        A string is a path: any string without a NUL character (whether it exists is the
        notebook's to say).
    file, folder : bool
        A string is ``""`` (the notebook's default) or a path, as ``path``, of an existing
        file (folder); a relative path is taken from the checkout, the kernel's working
        directory.
    """

    min: float | str | None = None
    max: float | str | None = None
    above: float | str | None = None
    below: float | str | None = None
    choices: tuple | None = None
    length: tuple[int, int] | None = None
    unique: bool = False
    increasing: bool = False
    item: Allowed | None = None
    pattern: str | None = None
    what: str | None = None
    path: bool = False
    file: bool = False
    folder: bool = False

    def references(self) -> list[str]:
        """The other parameters a bound names.

        Returns
        -------
        list of str
            The names, in the order min, max, above, below.
        """
        return [b for b in (self.min, self.max, self.above, self.below) if isinstance(b, str)]

    def bounded(self) -> bool:
        """Whether a number is bounded on both sides.

        Returns
        -------
        bool
            True if a lower (``min``/``above``) and an upper (``max``/``below``) bound are
            declared.
        """
        return ((self.min is not None or self.above is not None)
                and (self.max is not None or self.below is not None))


_FLAGS = ("unique", "increasing", "path", "file", "folder")
_BOUNDS = ("min", "max", "above", "below")


def _comments(source: str) -> dict[int, str]:
    """``{line: comment text}`` of a cell's source (the text after ``#``)."""
    out = {}
    try:
        for tok in tokenize.generate_tokens(io.StringIO(source).readline):
            if tok.type == tokenize.COMMENT:
                out[tok.start[0]] = tok.string[1:].strip()
    except (tokenize.TokenError, SyntaxError):
        pass  # ast.parse says what is wrong with the cell
    return out


def _parse_allowed(comment: str, where: str) -> Allowed:
    start = comment.index("allowed(")
    for end in range(start + len("allowed("), len(comment) + 1):
        if comment[end - 1] != ")":
            continue
        try:
            node = ast.parse(comment[start:end], mode="eval").body
        except SyntaxError:
            continue
        return _allowed_of(node, where)
    raise ValueError(f"{where}: the comment {comment!r} holds no complete allowed(...)")


def _allowed_of(node: ast.expr, where: str) -> Allowed:
    if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id == "allowed") or node.args:
        raise ValueError(f"{where}: expected allowed(keyword=literal, ...); got "
                         f"{ast.unparse(node)!r}")
    known = [f.name for f in fields(Allowed)]
    given: dict[str, Any] = {}
    for kw in node.keywords:
        if kw.arg not in known:
            raise ValueError(f"{where}: allowed() takes {known}; got {kw.arg!r}")
        if kw.arg == "item":
            given["item"] = _allowed_of(kw.value, f"{where} (item)")
            continue
        try:
            value = ast.literal_eval(kw.value)
        except ValueError:
            raise ValueError(f"{where}: allowed({kw.arg}=...) must be a literal; got "
                             f"{ast.unparse(kw.value)!r}") from None
        given[kw.arg] = value
    for key in _BOUNDS:
        value = given.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(
                value, int | float | str) or (isinstance(value, float)
                                              and not math.isfinite(value))):
            raise ValueError(f"{where}: allowed({key}=...) must be a finite number or a "
                             f"parameter's name; got {value!r}")
    if "length" in given:
        n = given["length"]
        n = (n, n) if isinstance(n, int) else n
        if not (isinstance(n, tuple) and len(n) == 2 and all(
                isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in n)
                and n[0] <= n[1]):
            raise ValueError(f"{where}: allowed(length=...) must be n or (lo, hi); got {n!r}")
        given["length"] = n
    if "choices" in given:
        if not isinstance(given["choices"], tuple | list) or not given["choices"]:
            raise ValueError(f"{where}: allowed(choices=...) must be a tuple of values")
        given["choices"] = tuple(given["choices"])
    for key in _FLAGS:
        if key in given and not isinstance(given[key], bool):
            raise ValueError(f"{where}: allowed({key}=...) must be True or False")
    for key in ("pattern", "what"):
        if key in given and not isinstance(given[key], str):
            raise ValueError(f"{where}: allowed({key}=...) must be a string")
    if "pattern" in given:
        try:
            re.compile(given["pattern"])
        except re.error as exc:
            raise ValueError(f"{where}: allowed(pattern=...) is not a regular expression: "
                             f"{exc}") from None
    return Allowed(**given)


def _fits(allowed: Allowed, base: tuple, where: str) -> None:
    """Refuse a declaration that does not fit the parameter's type (a malformed notebook)."""
    kind, inner = base
    wrong = []
    if kind not in (int, float) and any(getattr(allowed, b) is not None for b in _BOUNDS):
        wrong.append("bounds")
    if kind is not list and (allowed.length or allowed.unique or allowed.increasing
                             or allowed.item):
        wrong.append("length, unique, increasing or item")
    if kind is not str and (allowed.pattern or allowed.what or allowed.path or allowed.file
                            or allowed.folder):
        wrong.append("pattern, what, path, file or folder")
    if allowed.file and allowed.folder:
        raise ValueError(f"{where}: allowed(...) gives file and folder; a path is one of them")
    if wrong:
        raise ValueError(f"{where}: allowed(...) gives {' and '.join(wrong)}, which a "
                         f"{_describe_kinds((base,))} does not take")
    if allowed.item is not None:
        if inner is None:
            raise ValueError(f"{where}: allowed(item=...) needs the items' type (a non-empty "
                             "default or an annotation list[...])")
        _fits(allowed.item, _base(inner), where + " (item)")


def _number(x: float) -> str:
    return format(x, "g") if isinstance(x, float) else repr(x)


def _bound(b: float | str, refs: Mapping[str, Any]) -> str:
    if isinstance(b, str):
        value = refs.get(b)
        return f"{b} ({_number(value)})" if isinstance(value, int | float) else b
    return _number(b)


def _describe_allowed(allowed: Allowed | None, base: tuple, refs: Mapping[str, Any]) -> str:
    """What ``allowed`` says, in words: ``an integer >= 2 and <= 100000``."""
    kind, inner = base
    a = allowed or Allowed()
    noun = {int: "an integer", float: "a finite number", str: "a string", list: "a list",
            bool: "True or False"}.get(kind, _describe_kinds((base,)))
    parts = []
    for key, op in (("min", ">="), ("above", ">"), ("max", "<="), ("below", "<")):
        b = getattr(a, key)
        if b is not None:
            parts.append(f"{op} {_bound(b, refs)}")
    words = f"{noun} {' and '.join(parts)}" if parts else noun
    if a.choices is not None:
        words = "one of " + ", ".join(repr(c) for c in a.choices)
    if a.pattern is not None:
        words = a.what or f"a string matching {a.pattern!r}"
    if a.path:
        words = "a path (any string without a NUL character)"
    for flag in ("file", "folder"):
        if getattr(a, flag):
            words = f"'' or an existing {flag} (a relative path from the checkout)"
    if kind is list:
        if a.length is not None:
            lo, hi = a.length
            words += (f" of {lo} item{'s' if lo != 1 else ''}" if lo == hi
                      else f" of {lo} to {hi} items")
        words += "".join(f", {flag}" for flag, on in (("distinct", a.unique),
                                                       ("increasing", a.increasing)) if on)
        if a.item is not None or inner is not None:
            words += ", each " + _describe_allowed(a.item, _base(inner or ((type(None), None),)),
                                                    refs)
    return words


def _broken(value: Any, allowed: Allowed | None, base: tuple, refs: Mapping[str, Any]
            ) -> str | None:
    """Why ``value`` (of the declared type) breaks ``allowed``: ``""`` for itself, ``"item
    3 is 5"`` for an item of a list; None if it does not."""
    kind, inner = base
    a = allowed or Allowed()
    if kind is float:
        try:
            if not math.isfinite(float(value)):
                return ""
        except OverflowError:
            return ""
    if kind in (int, float):
        for key, ok in (("min", lambda v, b: v >= b), ("above", lambda v, b: v > b),
                        ("max", lambda v, b: v <= b), ("below", lambda v, b: v < b)):
            b = getattr(a, key)
            if isinstance(b, str):
                b = refs.get(b)
                if isinstance(b, bool) or not isinstance(b, int | float):
                    continue  # the other parameter is not a number (None): no bound
            if b is not None and not ok(value, b):
                return ""
    if a.choices is not None and (value not in a.choices or isinstance(value, bool)):
        return ""
    if kind is str:
        if a.pattern is not None and re.fullmatch(a.pattern, value) is None:
            return ""
        if (a.path or a.file or a.folder) and "\x00" in value:
            return ""
        if (a.file or a.folder) and value:
            root = find_root()
            where = root / value  # an absolute value stays itself
            if not (where.is_file() if a.file else where.is_dir()):
                return (f"no such {'file' if a.file else 'folder'} {where.resolve()}"
                        + ("" if Path(value).is_absolute() else f", relative to {root}"))
    if kind is list:
        if a.length is not None and not a.length[0] <= len(value) <= a.length[1]:
            return f"it has {len(value)}"
        if a.unique and len(set(map(repr, value))) != len(value):
            return "an item repeats"
        if a.increasing and any(not x < y for x, y in zip(value[:-1], value[1:], strict=True)):
            return "its items are not increasing"
        for i, v in enumerate(value):
            why = _broken(v, a.item, _base(inner or ((type(None), None),)), refs)
            if why is not None:
                return f"item {i} is {v!r}" + (f", where {why}" if why else "")
    return None


# -- the checks ----------------------------------------------------------------------------------
def parameter_rules(stem: str) -> dict[str, Any]:
    """The notebook's declared rules between parameters (``metadata.resetlab.parameters``).

    Parameters
    ----------
    stem : str
        The notebook's stem.

    Returns
    -------
    dict
        ``"together"`` (groups of parameters given all or none), ``"same_length"`` (groups
        of list parameters of one length) and ``"requires"`` (``{name: [names it needs]}``);
        empty when the notebook declares none.

    Raises
    ------
    ParameterError
        If there is no such notebook.
    """
    rules = _read(stem).metadata.get("resetlab", {}).get("parameters", {})
    return {"together": [list(g) for g in rules.get("together", [])],
            "same_length": [list(g) for g in rules.get("same_length", [])],
            "requires": {k: list(v) for k, v in rules.get("requires", {}).items()}}


def _matches(value: Any, kinds: tuple) -> bool:
    for kind, inner in kinds:
        if kind is type(None):
            if value is None:
                return True
        elif kind is bool:
            if isinstance(value, bool):
                return True
        elif kind is float:
            if isinstance(value, int | float) and not isinstance(value, bool):
                return True
        elif kind is int:
            if isinstance(value, int) and not isinstance(value, bool):
                return True
        elif kind is list:
            if isinstance(value, list) and (inner is None or all(_matches(v, inner)
                                                                 for v in value)):
                return True
        elif isinstance(value, kind):
            return True
    return False


def _describe_kinds(kinds: tuple) -> str:
    def one(kind, inner):
        name = "None" if kind is type(None) else kind.__name__
        return f"list[{_describe_kinds(inner)}]" if kind is list and inner else name
    return " | ".join(one(k, i) for k, i in kinds)


def _shown(value: Any, limit: int = 200) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def check_parameters(stem: str, parameters: Mapping[str, Any]) -> dict[str, Any]:
    """Refuse unknown names, values of another type or out of range, and inconsistent sets.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    parameters : mapping
        ``{name: value}`` to run it with.

    Returns
    -------
    dict
        A copy of ``parameters``.

    Raises
    ------
    ParameterError
        With one line naming the parameter, its value and what is allowed (the type, then
        the notebook's ``allowed(...)`` declaration, then the rules between parameters).
    ValueError
        If the notebook's ``parameters`` cell is malformed (:func:`declared_parameters`).
    """
    declared = _declared(stem)
    if not isinstance(parameters, Mapping):
        raise ParameterError(f"parameters of {stem!r} must be a mapping {{name: value}}; got "
                             f"{type(parameters).__name__}")
    unknown = sorted(map(str, set(parameters) - set(declared)))
    if unknown:
        raise ParameterError(f"notebook {stem!r} defines no parameter {unknown}; "
                             f"it defines {sorted(declared)}")
    for name, value in parameters.items():
        default, kinds, _ = declared[name]
        if not _matches(value, kinds):
            raise ParameterError(f"parameter {name!r} of {stem!r} must be "
                                 f"{_describe_kinds(kinds)} (default {default!r}); got "
                                 f"{_shown(value)}")
    refs = {k: parameters.get(k, d) for k, (d, _, _) in declared.items()}
    for name, value in parameters.items():
        default, kinds, allowed = declared[name]
        if value is None:
            continue
        base = _base(kinds)
        why = _broken(value, allowed, base, refs)
        if why is not None:
            raise ParameterError(f"parameter {name!r} of {stem!r} must be "
                                 f"{_describe_allowed(allowed, base, refs)} (default "
                                 f"{default!r}); got {_shown(value)}"
                                 + (f" ({why})" if why else ""))
    for name, (default, kinds, allowed) in declared.items():  # a default bound by a given value
        if (name in parameters or allowed is None or default is None
                or not set(allowed.references()) & set(parameters)):
            continue
        base = _base(kinds)
        if _broken(default, allowed, base, refs) is not None:
            raise ParameterError(f"parameter {name!r} of {stem!r} must be "
                                 f"{_describe_allowed(allowed, base, refs)}; its default "
                                 f"{default!r} is not: give {name} too")
    rules = parameter_rules(stem)
    given = {k for k, v in parameters.items() if v is not None}
    for group in rules["together"]:
        have = [g for g in group if g in given]
        if have and len(have) != len(group):
            missing = [g for g in group if g not in given]
            raise ParameterError(f"parameters {group} of {stem!r} go together: {have} given "
                                 f"without {missing}")
        lists = [parameters[g] for g in have if isinstance(parameters[g], list)]
        if len({len(v) for v in lists}) > 1:
            raise ParameterError(f"parameters {group} of {stem!r} must be lists of one length; "
                                 f"got lengths {[len(v) for v in lists]}")
    for group in rules["same_length"]:
        values = {g: parameters.get(g, declared[g][0]) for g in group}
        lists = {g: v for g, v in values.items() if isinstance(v, list)}
        if len({len(v) for v in lists.values()}) > 1:
            raise ParameterError(f"parameters {group} of {stem!r} must be lists of one length "
                                 "(one entry per case); got lengths "
                                 f"{ {g: len(v) for g, v in lists.items()} }")
    for name, needs in rules["requires"].items():
        if name in parameters and not all(n in given for n in needs):
            raise ParameterError(f"parameter {name!r} of {stem!r} has no effect without {needs} "
                                 f"(it applies to custom designs only); give them or drop it")
    return dict(parameters)


def _checkouts() -> list[Path]:
    """The checkout the runner runs, and the one the package is installed from (if any)."""
    here = Path(__file__).resolve().parents[3]
    roots = [find_root()]
    if (here / "expected").is_dir() and (here / "notebooks").is_dir() and here not in roots:
        roots.append(here)
    return roots


def check_out_dir(out_dir: Path | str) -> Path:
    """Refuse an output folder that is a file or inside the checkout's sources.

    Parameters
    ----------
    out_dir : pathlib.Path or str
        The folder (it need not exist).

    Returns
    -------
    pathlib.Path
        The folder, resolved.

    Raises
    ------
    ParameterError
        If ``out_dir`` is empty, a file, the checkout itself, or inside one of its
        :data:`SOURCE_FOLDERS` (``build/`` and any folder outside the checkout are fine).
    FileNotFoundError
        If no checkout is found.
    """
    if not isinstance(out_dir, str | os.PathLike) or not str(out_dir):
        raise ParameterError(f"out_dir must name a folder; got {out_dir!r}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"out_dir={str(out)!r} is a file, not a folder")
    resolved = out.resolve()
    for root in _checkouts():
        if resolved == root:
            raise ParameterError(f"out_dir={str(out)!r} is the checkout {root} itself (its "
                                 "notebooks/ would be overwritten); write under build/ or "
                                 "outside the checkout")
        for name in SOURCE_FOLDERS:
            if resolved.is_relative_to(root / name):
                raise ParameterError(f"out_dir={str(out)!r} is inside the checkout's sources "
                                     f"({root / name}); write under build/ or outside the "
                                     "checkout")
    return resolved


def _out_dir(out_dir: Path | str | None, stem: str) -> Path:
    out = check_out_dir(out_dir if out_dir is not None else build_dir() / "runs" / stem)
    try:
        (out / "notebooks").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"out_dir={str(out)!r} cannot be written: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise ParameterError(f"out_dir={str(out)!r} is not writable")
    return out


class _PapermillInference(logging.Filter):
    """Drops papermill's warnings from its own reading of the parameters cell.

    papermill reads a parameters cell's assignments by a regular expression that takes a
    line with a second ``=`` for one it cannot parse (``n = 2  # allowed(min=2)``), warns
    about it and then about each passed value as an unknown parameter; the runner has
    checked every value against the cell itself (:func:`check_parameters`), so those
    warnings are noise. Every other message of papermill's logger passes.
    """

    DROPPED = ("Unable to parse line", "Passed unknown parameter")

    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith(self.DROPPED)


_PAPERMILL_FILTER = _PapermillInference()


def run_notebook(stem: str, parameters: Mapping[str, Any] | None = None,
                 out_dir: Path | str | None = None, kernel_name: str = "python3") -> Path:
    """Execute ``notebooks/<stem>.ipynb`` with papermill; return the executed notebook's path.

    ``out_dir`` (default ``build/runs/<stem>``) receives ``notebooks/<stem>.ipynb``
    and whatever the notebook writes under its ``out_dir`` parameter, which is
    set to the same folder (passing ``out_dir`` also as a parameter is refused).

    Parameters
    ----------
    stem : str
        The notebook's stem.
    parameters : mapping, optional
        ``{name: value}`` for the notebook's ``parameters`` cell (checked by
        :func:`check_parameters`).
    out_dir : pathlib.Path or str, optional
        Output folder (created if missing; checked by :func:`check_out_dir`).
    kernel_name : str
        The Jupyter kernel to run the notebook in.

    Returns
    -------
    pathlib.Path
        ``<out_dir>/notebooks/<stem>.ipynb``, the executed notebook.

    Raises
    ------
    ParameterError
        For a bad stem, parameter or output folder (before anything runs).
    NotebookFailed
        If a cell raised; the partly executed copy is kept as ``<stem>.failed.ipynb``.
    KeyboardInterrupt
        On Ctrl-C (no executed notebook is written).
    ImportError
        If papermill or nbformat is not installed (the paper extra), in one line saying so.
    """
    params = dict(parameters or {})
    if "out_dir" in params:
        raise ParameterError("give the output folder once, as out_dir= (--out-dir), not also "
                             "as the notebook parameter out_dir")
    check_parameters(stem, params)
    source = notebook_path(stem)
    out = _out_dir(out_dir, stem)

    pm = require("papermill", "paper", "resetlab.paper.runner.run_notebook runs the notebooks "
                 "with papermill")
    from traitlets.config import Config  # papermill's dependency

    for name in ("papermill", "papermill.translators"):  # a filter is added once (a set)
        logging.getLogger(name).addFilter(_PAPERMILL_FILTER)

    params["out_dir"] = str(out)
    target = out / "notebooks" / f"{stem}.ipynb"
    failed = target.with_name(f"{stem}.failed.ipynb")
    sockets = tempfile.mkdtemp(prefix="resetlab-kernel-")
    partial = target.with_name(f".{stem}.partial.ipynb")
    ipc = Config({"KernelManager": {"transport": "ipc", "ip": os.path.join(sockets, "k")}})
    try:
        # The kernel runs in a session of its own (jupyter_client's launcher on POSIX): Ctrl-C,
        # SIGINT to the terminal's process group, reaches the runner alone, which kills the
        # kernel (shutdown_kernel="immediate": a busy kernel would answer a shutdown request
        # only when its cell ends), and the kernel ends with the runner (JPY_PARENT_PID).
        # nbclient's asynchronous kernel manager, so that nothing waits for a busy kernel's
        # reply while the run is ended.
        pm.execute_notebook(str(source), str(partial), parameters=params, kernel_name=kernel_name,
                            config=ipc, cwd=str(find_root()), progress_bar=False,
                            shutdown_kernel="immediate")
        partial.replace(target)  # the commit point: the notebook ran to the end
        failed.unlink(missing_ok=True)
    except pm.PapermillExecutionError as exc:
        if exc.ename == "KeyboardInterrupt":  # Ctrl-C reached the kernel first
            raise KeyboardInterrupt from None
        if partial.exists():
            partial.replace(failed)
        raise NotebookFailed(stem, exc.ename, exc.evalue,
                             failed if failed.exists() else None) from None
    finally:
        shutil.rmtree(sockets, ignore_errors=True)
        partial.unlink(missing_ok=True)  # interrupted: no executed notebook, no stamp
    return target


# -- the commands --------------------------------------------------------------------------------
class CommandParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose errors are one line on stderr, with exit code 2.

    argparse prints the usage before its error; a command of the suite prints only
    ``<prog>: error: <message> (--help for usage)``, as it answers every other user error.

    Parameters
    ----------
    *args, **kwargs
        As for ``argparse.ArgumentParser``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:
        """Print ``<prog>: error: <message>`` on stderr and exit with status 2.

        Parameters
        ----------
        message : str
            What argparse refused.

        Raises
        ------
        SystemExit
            Always, with status 2.
        """
        self.exit(2, f"{self.prog}: error: {message} (--help for usage)\n")


@contextlib.contextmanager
def checking_arguments(what: str = "") -> Iterator[None]:
    """Count a ``ValueError`` or ``TypeError`` raised in the block as a refused argument.

    Around the checks of a command's arguments that the library makes (an address, a file
    to load): their errors are the user's, answered in one line (:class:`UsageError`); the
    same exceptions raised later, while the command works, are bugs and keep their traceback.

    Parameters
    ----------
    what : str
        The argument checked, put before the message (``"--scheduler"``); empty: none.

    Yields
    ------
    None

    Raises
    ------
    UsageError
        For a ``ValueError`` or ``TypeError`` raised in the block.
    """
    try:
        yield
    except UsageError:
        raise
    except (ValueError, TypeError) as exc:
        raise UsageError(f"{what}: {exc}" if what else str(exc)) from exc


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror and exc.filename is not None:
        text = f"{exc.filename}: {exc.strerror}"
    else:
        text = str(exc) or type(exc).__name__
    return "; ".join(line.strip() for line in text.splitlines() if line.strip())


def run_command(prog: str, body: Callable[[Sequence[str]], int],
                argv: Sequence[str] | None = None,
                user_errors: tuple[type[BaseException], ...] = ()) -> int:
    """Run a command's ``body(argv)``, answering a user error in one line with exit code 2.

    A user error is a :class:`UsageError` (an argument refused, also through
    :func:`checking_arguments`), a :class:`ParameterError`, a ``FileNotFoundError`` (a
    missing file, no checkout), another ``OSError`` about a path (one with a file name:
    unreadable, a folder for a file), an optional dependency not installed (the
    ``MissingExtraError`` of :func:`resetlab._extras.require`, naming the extra to install),
    or one of ``user_errors``: it is printed as
    ``<prog>: error: <message>`` on one line of stderr. Ctrl-C prints ``<prog>:
    interrupted`` and gives 130. Any other exception is a bug: it propagates, traceback
    and all.

    Parameters
    ----------
    prog : str
        The command's name, as its parser prints it (``python -m resetlab.paper.compare``).
    body : callable
        ``body(argv) -> int``: the command.
    argv : sequence of str, optional
        Its arguments (default ``sys.argv[1:]``).
    user_errors : tuple of exception classes
        The command's own user errors (a bad controller file, an unstable controller).

    Returns
    -------
    int
        ``body``'s status, 2 for a user error, 130 if interrupted.

    Raises
    ------
    SystemExit
        As ``body`` raises it (argparse: 2 for a refused option, 0 for ``--help``).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return body(argv)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except (UsageError, ParameterError, FileNotFoundError, MissingExtraError,
            *user_errors) as exc:
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.filename is None:
            raise
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return 2


def _value(text: str) -> Any:
    try:
        return ast.literal_eval(text)
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return text


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: run one notebook; exit 0 on success, 1 if it failed, 2 for bad arguments.

    Ctrl-C ends the run with status 130. Every refused argument (an unknown stem, a
    parameter unknown, of the wrong type, out of its range or given twice, an output
    folder inside the sources, no checkout) is one line on stderr, before a kernel starts.

    Parameters
    ----------
    argv : sequence of str, optional
        ``STEM [-p NAME VALUE ...] [--out-dir DIR]`` (each VALUE a Python literal, else a
        string); default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, 1 (a cell raised), 2 (a bad argument) or 130 (interrupted).

    Raises
    ------
    SystemExit
        With status 2 for arguments argparse refuses, and 0 for ``--help``.
    """
    return run_command(PROG, _main, argv)


def _main(argv: Sequence[str]) -> int:
    p = CommandParser(prog=PROG, description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("stem")
    p.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                   metavar=("NAME", "VALUE"), help="a parameter (Python literal)")
    p.add_argument("--out-dir", default=None, help="output folder (default build/runs/STEM)")
    args = p.parse_args(argv)
    names = [k for k, _ in args.parameter]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise UsageError(f"a parameter is given twice: {twice}")
    params = {k: _value(v) for k, v in args.parameter}
    try:
        path = run_notebook(args.stem, params, args.out_dir)
    except NotebookFailed as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"interrupted: {args.stem} did not finish; no executed notebook was written",
              file=sys.stderr)
        return 130
    print(f"executed {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
