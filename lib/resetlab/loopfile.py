"""A designed reset control loop saved as JSON and loaded back, every response unchanged.

:func:`save_loop` writes a :class:`~resetlab.loop.ResetLoop` or
:class:`~resetlab.loop.DualLoop` as it is (the numbers of its blocks, not the design
parameters that made them), and :func:`load_loop` rebuilds it; :func:`loop_to_dict` and
:func:`loop_from_dict` do the same in memory. Floats are written by Python's ``json``
(their shortest ``repr``, which reads back to the same double), so the loaded matrices and
coefficients are bit for bit the saved ones, and so is every frequency response of the loop
(``open_loop``, the HOSIDFs, ``sensitivity``, ...). One exception, of
:mod:`resetlab.plant`'s making: :meth:`~resetlab.plant.ModalPlant.from_dict` normalises the
saved residues again, which is exact when they sum to 1.0 in floating point (as the
calibrated stage's do) and may otherwise move a residue by its last bit.

Schema ``resetlab.loop/1``
--------------------------
A JSON object with, in this order:

- ``schema``: ``"resetlab.loop/1"``; ``kind``: ``"ResetLoop"`` or ``"DualLoop"``;
  ``name`` and ``description``: strings (free text).
- ``plant``: a block (below) for a python-control plant; ``{"type": "modal", ...}`` with the
  fields of :meth:`resetlab.plant.ModalPlant.to_dict` (the plant file's form) for a
  :class:`~resetlab.plant.ModalPlant`; ``null`` for any other plant object (a
  :class:`~resetlab.plant.DelayedPlant`, a callable), with ``plant_note`` naming its type:
  :func:`load_loop` then needs ``plant=``.
- ``reset``: ``{"type": "element", "A_R", "B_R", "C_R", "D_R", "A_rho"}`` (a
  :class:`~resetlab.reset.ResetElement`, matrices as lists of rows: ``n x n``, ``n x 1``,
  ``1 x n``, a number, ``n x n``) or ``null`` (a linear loop). A CgLp given to the loop was
  split by it into this element and a linear part inside ``c_pos``.
- The blocks, ``null`` when absent: a ``ResetLoop`` has ``c_pre``, ``c_par``, ``c_pos``,
  ``shaping``, ``damping``; a ``DualLoop`` has ``tracking``, ``shaping``, ``damping``.

Blocks: ``{"type": "tf", "num": [...], "den": [...]}`` (descending powers of ``s``, ``s`` in
rad/s); ``{"type": "ss", "A", "B", "C", "D"}`` (lists of rows); ``{"type": "frd", "omega":
[...], "re": [...], "im": [...]}`` (measured data, ``omega`` [rad/s] strictly increasing, as
:func:`resetlab.frf.as_frd` takes it). Every field is required and no other is allowed;
numbers are finite and at most 1e150 in magnitude (:data:`MAX_MAGNITUDE`). Loading refuses a
wrong schema or kind, a missing, unknown or duplicated field, a value that is not such a
number, a matrix of the wrong shape, and a file that is not UTF-8 JSON, is larger than 64 MiB
or nests more than 64 levels (:mod:`resetlab._files`), with a ``ValueError`` naming the file,
the field (``reset.A_R[0][1]``) and the value (or the byte's offset).
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

import control as ct
import numpy as np
from numpy.typing import NDArray

from ._files import parse_json, read_user_text, write_text
from ._validate import describe
from .frf import as_frd
from .loop import DualLoop, ResetLoop, UnstableLoopError
from .plant import ModalPlant
from .reset import ResetElement

__all__ = ["SCHEMA", "MAX_MAGNITUDE", "load_loop", "loop_from_dict", "loop_to_dict", "save_loop"]

#: The schema (and version) this module reads and writes.
SCHEMA = "resetlab.loop/1"
_HEAD = ("schema", "kind", "name", "description", "plant", "reset")
_BLOCKS = {"ResetLoop": ("c_pre", "c_par", "c_pos", "shaping", "damping"),
           "DualLoop": ("tracking", "shaping", "damping")}
_KINDS = {"ResetLoop": ResetLoop, "DualLoop": DualLoop}
_FIELDS = {"tf": ("num", "den"), "ss": ("A", "B", "C", "D"), "frd": ("omega", "re", "im"),
           "element": ("A_R", "B_R", "C_R", "D_R", "A_rho")}
_MODAL = tuple(f.name for f in dataclasses.fields(ModalPlant))
#: Largest magnitude of a number of a loop file: the product of two stays a finite double
#: (1e300 < 1.8e308), as the loop's arithmetic (series connections, closing the loop) needs;
#: the coefficients of a physical block are far below it (a 20th-order polynomial in s
#: [rad/s] with roots at 1e6 rad/s has coefficients up to about 1e125).
MAX_MAGNITUDE = 1e150


# -- writing ----------------------------------------------------------------------------------
def _floats(values: object, name: str) -> list:
    """``values`` (an array) as nested lists of Python floats, all finite."""
    arr = np.asarray(values)
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise TypeError(f"{name} must hold real numbers to be saved; got {describe(values)}")
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite to be saved; got {describe(arr.tolist())}")
    return arr.tolist()


def _block_to_dict(sys: object, name: str) -> dict | None:
    if sys is None:
        return None
    if type(sys) is ct.TransferFunction:
        return {"type": "tf", "num": _floats(sys.num_array[0, 0], f"{name}.num"),
                "den": _floats(sys.den_array[0, 0], f"{name}.den")}
    if type(sys) is ct.StateSpace:
        return {"type": "ss", **{k: _floats(getattr(sys, k), f"{name}.{k}") for k in "ABCD"}}
    if type(sys) is ct.FrequencyResponseData:
        h = np.asarray(sys.frdata).reshape(-1)
        try:
            as_frd(sys.omega, h)  # a file that saves must load
        except ValueError as exc:
            raise ValueError(f"{name}: {exc}") from None
        return {"type": "frd", "omega": _floats(sys.omega, f"{name}.omega"),
                "re": _floats(h.real, f"{name}.re"), "im": _floats(h.imag, f"{name}.im")}
    raise TypeError(f"{name} cannot be saved: a block must be a python-control "
                    f"TransferFunction, StateSpace or FrequencyResponseData (or None); "
                    f"got {describe(sys)}")


def _plant_to_dict(plant: object) -> dict:
    if isinstance(plant, ct.LTI):
        return {"plant": _block_to_dict(plant, "plant")}
    if type(plant) is ModalPlant:
        data = {"type": "modal", **plant.to_dict()}
        try:
            json.dumps(data, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"plant cannot be saved: its provenance is not plain JSON data "
                            f"({exc})") from None
        return {"plant": data}
    return {"plant": None, "plant_note": f"{type(plant).__name__} (not saved: no plain-data "
                                         "form); load_loop needs plant="}


def _element_to_dict(reset: ResetElement | None) -> dict | None:
    if reset is None:
        return None
    return {"type": "element", **{k: _floats(getattr(reset, k), f"reset.{k}")
                                  for k in _FIELDS["element"]}}


def loop_to_dict(loop: ResetLoop, *, name: str = "", description: str = "") -> dict:
    """The loop as plain data of the schema ``resetlab.loop/1`` (what :func:`save_loop` writes).

    Parameters
    ----------
    loop : ResetLoop or DualLoop
        The loop (exactly one of the two classes).
    name : str
        A name for the loop (free text).
    description : str
        What it is (free text).

    Returns
    -------
    dict
        JSON-ready data: ``schema``, ``kind``, ``name``, ``description``, ``plant`` (and
        ``plant_note`` when the plant is not saved), ``reset`` and the blocks.

    Raises
    ------
    TypeError
        If ``loop`` is not a ResetLoop or DualLoop, ``name`` or ``description`` is not a
        string, or a block cannot be written (the message names it).
    ValueError
        If a block holds a value that is not finite, or a DualLoop has ``c_pre`` or
        ``c_par`` set (a DualLoop file has no such block: make it a ResetLoop).

    Examples
    --------
    >>> import control as ct
    >>> import resetlab as rl
    >>> loop = rl.ResetLoop(ct.tf([1.0], [1.0, 1.0]), rl.clegg(), c_pos=2.0)
    >>> data = rl.loop_to_dict(loop, name="Clegg")
    >>> list(data)[:4], data["c_pos"]
    (['schema', 'kind', 'name', 'description'], {'type': 'tf', 'num': [2.0], 'den': [1.0]})
    """
    kind = next((k for k, cls in _KINDS.items() if type(loop) is cls), None)
    if kind is None:
        raise TypeError(f"loop must be a ResetLoop or a DualLoop; got {describe(loop)}")
    for label, text in (("name", name), ("description", description)):
        if not isinstance(text, str):
            raise TypeError(f"{label} must be a string; got {describe(text)}")
    if kind == "DualLoop" and (loop.c_pre is not None or loop.c_par is not None):
        raise ValueError("the DualLoop has c_pre or c_par set, which a DualLoop file does not "
                         "hold: build it as a ResetLoop to save it")
    data = {"schema": SCHEMA, "kind": kind, "name": name, "description": description,
            **_plant_to_dict(loop.plant), "reset": _element_to_dict(loop.reset)}
    data.update({b: _block_to_dict(getattr(loop, b), b) for b in _BLOCKS[kind]})
    return data


def save_loop(loop: ResetLoop, path: str | Path, *, name: str = "",
              description: str = "") -> Path:
    """Write ``loop`` as JSON (schema ``resetlab.loop/1``) to ``path``, by rename.

    Parameters
    ----------
    loop : ResetLoop or DualLoop
        The loop.
    path : str or pathlib.Path
        The file to write (its folder is made; an existing file is replaced).
    name : str
        A name for the loop (free text).
    description : str
        What it is (free text).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    TypeError, ValueError
        As :func:`loop_to_dict`; nothing is written then.

    Examples
    --------
    A PI and a 20 deg CgLp on a mass-spring-damper, and the same loop read back:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    >>> G = ct.tf([1e6], [1, 200, 1e6])
    >>> loop = rl.DualLoop(G, None, cg.linear_part * rl.pi_controller(0.3, 600.0),
    ...                    reset=cg.reset_element)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     back = rl.load_loop(rl.save_loop(loop, Path(tmp) / "mine.json", name="mine"))
    >>> w = np.geomspace(10.0, 1e4, 50)
    >>> bool(np.array_equal(back.open_loop(w, 3), loop.open_loop(w, 3)))
    True
    """
    data = loop_to_dict(loop, name=name, description=description)
    return write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


# -- reading ----------------------------------------------------------------------------------
def _bad(path: str, reason: str, value: object) -> ValueError:
    return ValueError(f"{path}: {reason}; got {describe(value)}")


def _object(data: object, path: str, kind: str) -> dict:
    """``data`` as an object with exactly the fields of ``kind`` (and ``type``)."""
    if not isinstance(data, dict):
        raise _bad(path, "must be a JSON object", data)
    want = ("type", *_FIELDS[kind])
    missing = [k for k in want if k not in data]
    extra = sorted(set(data) - set(want))
    if missing or extra:
        raise _bad(path, f"a {kind!r} block has exactly the fields {list(want)}; missing "
                         f"{missing}, unknown {extra}", data)
    return data


def _number(value: object, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _bad(path, "must be a number", value)
    if isinstance(value, float) and not math.isfinite(value):
        raise _bad(path, "must be a finite number", value)
    if isinstance(value, int) and abs(value) > 10**20:
        digits = f"an integer of {len(str(abs(value)))} digits"
        if abs(value) > sys.float_info.max:  # beyond any double
            raise ValueError(f"{path}: must be a finite number (a double reaches 1.8e308); "
                             f"got {digits}")
        if abs(value) > MAX_MAGNITUDE:
            raise ValueError(f"{path}: must be at most 1e150 in magnitude (the product of two "
                             f"numbers must stay a finite double); got {digits}")
    if abs(value) > MAX_MAGNITUDE:
        raise _bad(path, "must be at most 1e150 in magnitude (the product of two numbers must "
                         "stay a finite double)", value)
    return float(value)


def _vector(value: object, path: str, size: int | None = None) -> NDArray[np.float64]:
    if not isinstance(value, list) or (size is not None and len(value) != size):
        want = "a list of numbers" if size is None else f"a list of {size} numbers"
        raise _bad(path, f"must be {want}", value)
    return np.array([_number(v, f"{path}[{i}]") for i, v in enumerate(value)], dtype=float)


def _matrix(value: object, path: str, rows: int | None, cols: int | None
            ) -> NDArray[np.float64]:
    """A ``rows x cols`` matrix given as a list of rows (``rows = None``: any; ``cols = None``:
    square)."""
    rows = len(value) if rows is None and isinstance(value, list) else rows
    cols = rows if cols is None else cols
    if not isinstance(value, list) or len(value) != rows or not all(
            isinstance(r, list) and len(r) == cols for r in value):
        shape = "square" if rows is None else f"{rows} x {cols}"
        raise _bad(path, f"must be a {shape} matrix (a list of rows of numbers)", value)
    out = np.zeros((rows, cols))
    for i, row in enumerate(value):
        out[i] = _vector(row, f"{path}[{i}]", cols)
    return out


def _block(data: object, path: str, *, modal: bool = False) -> object:
    """A block (or the plant, with ``modal``) from its data; None for null."""
    if data is None:
        return None
    kinds = ("tf", "ss", "frd") + (("modal",) if modal else ())
    kind = data.get("type") if isinstance(data, dict) else None
    if kind not in kinds:
        raise _bad(path, f"must be null or an object of type {' | '.join(kinds)}", data)
    if kind == "modal":
        extra = sorted(set(data) - {"type", *_MODAL})
        if extra:
            raise _bad(path, f"unknown field(s) {extra} of a ModalPlant; allowed: "
                             f"{['type', *_MODAL]}", data)
        try:
            return ModalPlant.from_dict({k: v for k, v in data.items() if k != "type"})
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
    _object(data, path, kind)
    if kind == "tf":
        num, den = (_vector(data[k], f"{path}.{k}") for k in ("num", "den"))
        if num.size == 0 or not np.any(den):
            raise _bad(path, "needs a non-empty num and a den with a non-zero coefficient",
                       data)
        return ct.tf(num, den)
    if kind == "ss":
        a = _matrix(data["A"], f"{path}.A", None, None)
        n = a.shape[0]
        return ct.ss(a, _matrix(data["B"], f"{path}.B", n, 1),
                     _matrix(data["C"], f"{path}.C", 1, n), _matrix(data["D"], f"{path}.D", 1, 1))
    w = _vector(data["omega"], f"{path}.omega")
    h = _vector(data["re"], f"{path}.re", w.size).astype(complex)
    h.imag = _vector(data["im"], f"{path}.im", w.size)  # re + 1j im would lose a -0.0
    try:
        return as_frd(w, h)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def _element(data: object) -> ResetElement | None:
    if data is None:
        return None
    if not (isinstance(data, dict) and data.get("type") == "element"):
        raise _bad("reset", "must be null or an object of type element", data)
    _object(data, "reset", "element")
    a = _matrix(data["A_R"], "reset.A_R", None, None)
    n = a.shape[0]
    parts = (a, _matrix(data["B_R"], "reset.B_R", n, 1), _matrix(data["C_R"], "reset.C_R", 1, n),
             _number(data["D_R"], "reset.D_R"), _matrix(data["A_rho"], "reset.A_rho", n, n))
    try:
        return ResetElement(*parts)
    except ValueError as exc:
        raise ValueError(f"reset: {exc}") from None


def _head(data: object) -> str:
    """Check the schema, the kind and the top-level fields; return the kind."""
    if not isinstance(data, dict):
        raise _bad("top level", "must hold a JSON object", data)
    if data.get("schema") != SCHEMA:
        raise _bad("schema", f"must be {SCHEMA!r}", data.get("schema"))
    kind = data.get("kind")
    if not isinstance(kind, str) or kind not in _BLOCKS:
        raise _bad("kind", f"must be one of {list(_BLOCKS)}", kind)
    want = (*_HEAD, *_BLOCKS[kind])
    missing = [k for k in want if k not in data]
    extra = sorted(set(data) - set(want) - {"plant_note"})
    if missing or extra:
        raise _bad("top level", f"a {kind} has the fields {list(want)} (and plant_note); "
                               f"missing {missing}, unknown {extra}", sorted(data))
    for key in ("name", "description", "plant_note"):
        if not isinstance(data.get(key, ""), str):
            raise _bad(key, "must be a string", data[key])
    return kind


def _build(data: object, plant: object, check_stability: bool) -> ResetLoop:
    kind = _head(data)
    saved = _block(data["plant"], "plant", modal=True)
    if plant is None and saved is None:
        raise ValueError(f"plant: not saved (the plant was {data.get('plant_note', 'null')!r}): "
                         "pass the plant as load_loop(path, plant=...)")
    plant = saved if plant is None else plant
    reset = _element(data["reset"])
    blocks = {b: _block(data[b], b) for b in _BLOCKS[kind]}
    if kind == "DualLoop":
        if blocks["tracking"] is None:
            raise _bad("tracking", "must be a block (the DualLoop's C_t), not null", None)
        return DualLoop(plant, blocks["damping"], blocks["tracking"], reset, blocks["shaping"],
                        check_stability=check_stability)
    return ResetLoop(plant, reset, **blocks, check_stability=check_stability)


def loop_from_dict(data: dict, plant: object = None, source: str = "loop data", *,
                   check_stability: bool = True) -> ResetLoop:
    """Build the loop of plain data of the schema ``resetlab.loop/1`` (:func:`loop_to_dict`).

    Parameters
    ----------
    data : dict
        The loop's data.
    plant : control.LTI or plant object, optional
        The plant to use instead of the saved one (the controller on another plant);
        needed when the data hold no plant (``"plant": null``).
    source : str
        Where the data come from (a path), for the error messages.
    check_stability : bool
        Passed to the loop's constructor: raise if the base-linear closed loop is unstable.

    Returns
    -------
    ResetLoop or DualLoop
        As saved (``kind``).

    Raises
    ------
    ValueError
        Naming ``source``, the field and its value: a wrong schema or kind, a missing or
        unknown field, a value that is not a finite number or above 1e150 in magnitude
        (:data:`MAX_MAGNITUDE`), a matrix of the wrong shape, no plant saved and none
        given, or a block the loop refuses.
    resetlab.loop.UnstableLoopError
        With ``check_stability``, if the base-linear closed loop is unstable.
    TypeError
        If ``plant`` is not a plant.

    Examples
    --------
    >>> import control as ct
    >>> import numpy as np
    >>> import resetlab as rl
    >>> loop = rl.ResetLoop(ct.tf([1.0], [1.0, 1.0]), rl.clegg(), c_pos=2.0)
    >>> back = rl.loop_from_dict(rl.loop_to_dict(loop))
    >>> w = np.geomspace(0.1, 10.0, 5)
    >>> bool(np.array_equal(back.reset_hosidf(w, 3), loop.reset_hosidf(w, 3)))
    True
    >>> rl.loop_from_dict({**rl.loop_to_dict(loop), "kind": "Loop"}, source="mine.json")
    Traceback (most recent call last):
    ...
    ValueError: mine.json: kind: must be one of ['ResetLoop', 'DualLoop']; got 'Loop'
    """
    try:
        return _build(data, plant, check_stability)
    except UnstableLoopError as exc:
        raise UnstableLoopError(f"{source}: {exc}") from None
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


def _no_duplicates(pairs: list) -> dict:
    keys = [k for k, _ in pairs]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ValueError(f"duplicate field(s) {twice} in one JSON object")
    return dict(pairs)


def _no_constant(name: str) -> None:
    raise ValueError(f"{name} is not a finite number (JSON has no NaN or Infinity)")


def load_loop(path: str | Path, plant: object = None, *, check_stability: bool = True
              ) -> ResetLoop:
    """Read a loop written by :func:`save_loop` (schema ``resetlab.loop/1``).

    Parameters
    ----------
    path : str or pathlib.Path
        The JSON file.
    plant : control.LTI or plant object, optional
        The plant to use instead of the saved one (the controller on another plant);
        needed when the file holds no plant (``"plant": null``, e.g. a DelayedPlant).
    check_stability : bool
        Passed to the loop's constructor: raise if the base-linear closed loop is unstable.

    Returns
    -------
    ResetLoop or DualLoop
        The saved loop, every frequency response bit for bit the saved loop's (on the
        saved plant).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        Naming the path: the file is larger than 64 MiB, not UTF-8 (the byte's offset
        named), not JSON, nests lists and objects more than 64 levels deep, or has a
        duplicated field, or as :func:`loop_from_dict`.
    resetlab.loop.UnstableLoopError
        With ``check_stability``, if the base-linear closed loop is unstable.
    TypeError
        If ``plant`` is not a plant.

    Examples
    --------
    A loop on a plant given as a delayed model is saved without it:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import control as ct
    >>> import resetlab as rl
    >>> G = rl.DelayedPlant(ct.tf([1.0], [1.0, 1.0]), 1e-3)
    >>> loop = rl.ResetLoop(G, rl.clegg(), c_pos=2.0)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = rl.save_loop(loop, Path(tmp) / "loop.json")
    ...     back = rl.load_loop(path, plant=G)
    ...     rl.load_loop(path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: .../loop.json: plant: not saved (the plant was 'DelayedPlant (not saved...
    >>> back.plant is G
    True
    """
    path = Path(path)
    text = read_user_text(path, "loop file")  # FileContentError (a ValueError) names the path
    try:
        data = parse_json(text, object_pairs_hook=_no_duplicates, parse_constant=_no_constant)
    except ValueError as exc:  # not JSON, nested too deeply, or from the two hooks
        raise ValueError(f"{path}: {exc}") from None
    return loop_from_dict(data, plant, str(path), check_stability=check_stability)
