"""The paper's published numbers (``expected/``), this project's results
(``build/results/``), and the side-by-side comparison of the two.

One tidy CSV per notebook stem in each place. Expected rows carry
``artefact,case,quantity,value,unit,atol,rtol,kind,pinned,pinned_atol,pinned_rtol,source``
(:data:`EXPECTED_HEADER`); result rows carry ``artefact,case,quantity,value,unit,note``.
Each expected row has a kind: ``reproduced`` (a published result recomputed from
the paper's inputs), ``input`` (a design value the paper gives and the suite
uses: a transcription check) or ``known deviation`` (a published result the
model does not reach; the row is held to the model's current value, ``pinned``,
within ``pinned_atol + pinned_rtol |pinned|``).

The comparison joins on ``(artefact, case, quantity)``, refuses a unit
mismatch, and gives each expected row a verdict:

- ``pass``: a reproduced or input row within its tolerance of the paper's value;
- ``FAIL``: a reproduced or input row outside it;
- ``missing``: no result row (any kind);
- ``unchanged``: a known deviation within its pinned tolerance of the pinned
  value ("known deviation, unchanged");
- ``MOVED``: a known deviation that left its pinned value;
- ``RECOVERED``: a known deviation now within the paper's tolerance (the row
  is to be reclassified as ``reproduced``).

Only ``pass`` and ``unchanged`` pass. Claims of the paper are rows too:
unit ``verdict``, value 1 when the claim holds. :meth:`Comparison.summary`
counts rows by kind and verdict (:class:`Summary`).

Run ``python -m resetlab.paper.compare [STEM ...]`` to print the table for
the built results and exit non-zero on a mismatch.

The repository (``expected/``, ``notebooks/``, ``build/``) is found by
:func:`find_root`: the ``root`` argument, else the environment variable
``RESETLAB_ROOT``, else the nearest folder at or above the working directory
that holds ``expected/`` and ``notebooks/``; never from this module's location,
so an installed package works the same as a checkout.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .._files import atomic_open, decimal_number
from ..units import mag_to_db, rad_to_deg, rad_to_hz

__all__ = [
    "find_root",
    "expected_dir",
    "build_dir",
    "EXPECTED_HEADER",
    "RESULT_HEADER",
    "EXAMPLE_STEMS",
    "KINDS",
    "VERDICTS",
    "ExpectedRow",
    "ResultRow",
    "ComparisonRow",
    "Summary",
    "Comparison",
    "load_expected",
    "write_results",
    "read_results",
    "output_dir",
    "result",
    "claim",
    "verdict_lines",
    "print_verdicts",
    "margin_rows",
    "compare",
    "compare_stem",
    "count_within",
    "paper_stems",
    "compare_stems",
]

ROOT_VARIABLE = "RESETLAB_ROOT"


def find_root(root: Path | str | None = None) -> Path:
    """The repository root: ``root``, ``$RESETLAB_ROOT``, or the nearest checkout above.

    The nearest checkout is the nearest folder at or above the working directory holding
    ``expected/`` and ``notebooks/``.

    Parameters
    ----------
    root : pathlib.Path or str, optional
        The root to use (it must hold ``expected/``).

    Returns
    -------
    pathlib.Path
        The root, resolved.

    Raises
    ------
    FileNotFoundError
        If ``root`` (or ``$RESETLAB_ROOT``) holds no ``expected/`` folder, or no checkout
        is found (the message says how to name one).
    """
    if root is None:
        root = os.environ.get(ROOT_VARIABLE) or None
    if root is not None:
        path = Path(root).resolve()
        if not (path / "expected").is_dir():
            raise FileNotFoundError(f"root={str(root)!r} holds no expected/ folder: it is not "
                                    "a resetlab checkout")
        return path
    here = Path.cwd().resolve()
    for path in (here, *here.parents):
        if (path / "expected").is_dir() and (path / "notebooks").is_dir():
            return path
    raise FileNotFoundError(
        f"no resetlab checkout (a folder with expected/ and notebooks/) at or above {here}; "
        f"run from the repository, pass root=..., or set {ROOT_VARIABLE}")


def expected_dir(root: Path | str | None = None) -> Path:
    """``<root>/expected``.

    Parameters
    ----------
    root : pathlib.Path or str, optional
        The checkout (default: :func:`find_root`'s).

    Returns
    -------
    pathlib.Path
        The folder of the expected CSV files.

    Raises
    ------
    FileNotFoundError
        If no checkout is found.
    """
    return find_root(root) / "expected"


def build_dir(root: Path | str | None = None) -> Path:
    """``<root>/build``: where ``make all`` writes.

    Parameters
    ----------
    root : pathlib.Path or str, optional
        The checkout (default: :func:`find_root`'s).

    Returns
    -------
    pathlib.Path
        The build folder (whether or not it exists).

    Raises
    ------
    FileNotFoundError
        If no checkout is found.
    """
    return find_root(root) / "build"


EXPECTED_HEADER = ("artefact", "case", "quantity", "value", "unit", "atol", "rtol", "kind",
                   "pinned", "pinned_atol", "pinned_rtol", "source")
RESULT_HEADER = ("artefact", "case", "quantity", "value", "unit", "note")

#: Notebooks beyond the paper (the library's worked example, the automatic design, the
#: controller benchmark): their expected files hold their own targets, not the paper's values,
#: so the paper's comparison (the CLI's default) and the reproduction report's summary leave
#: them out (the report shows the scorecard's in a section of its own).
EXAMPLE_STEMS = ("toolbox_example", "design", "scorecard")
UNITS = frozenset({"Hz", "deg", "dB", "um", "1", "verdict", "s", "rad/s"})

#: Kinds of expected row.
REPRODUCED = "reproduced"
INPUT = "input"
KNOWN = "known deviation"
KINDS = (REPRODUCED, INPUT, KNOWN)

#: Verdicts of a compared row, in the order the table lists them (failing first).
FAIL = "FAIL"
MOVED = "MOVED"
RECOVERED = "RECOVERED"
MISSING = "missing"
UNCHANGED = "unchanged"
PASS = "pass"
VERDICTS = (FAIL, MOVED, RECOVERED, MISSING, UNCHANGED, PASS)
FAILING = frozenset({FAIL, MOVED, RECOVERED, MISSING})

#: How the summary names each kind and its passing verdict.
_KIND_WORDS = {REPRODUCED: ("published results", "reproduced within tolerance"),
               INPUT: ("design inputs", "transcribed"),
               KNOWN: ("known deviations", "unchanged")}
#: The words of a ``reproduced`` row of a library example (:data:`EXAMPLE_STEMS`): its own
#: target, not a published result.
_TARGET_WORDS = ("own targets", "met")


@dataclass(frozen=True)
class ExpectedRow:
    """One printed number of the paper (or one claim), its kind and its tolerance.

    Attributes
    ----------
    artefact, case, quantity : str, int, str
        The key, as in the results.
    value : float
        The paper's value in ``unit``.
    unit : str
        One of the result units (``Hz``, ``deg``, ``dB``, ``um``, ``1``, ``verdict``, ...).
    atol, rtol : float
        A result passes if ``|result - value| <= atol + rtol |value|``.
    source : str
        The paper's section or table and, for a known deviation, the reason in
        words (starting ``known deviation:``).
    kind : str
        ``reproduced``, ``input`` or ``known deviation`` (:data:`KINDS`).
    pinned, pinned_atol, pinned_rtol : float or None
        For a known deviation only (None otherwise): the model's value the
        row is held to, within ``pinned_atol + pinned_rtol |pinned|``.
    origin : str
        Where the row was read (``path:line``), for messages; not compared.

    Raises
    ------
    ValueError
        If a field is inconsistent (the message names the row and the field).
    """

    artefact: str
    case: int
    quantity: str
    value: float
    unit: str
    atol: float
    rtol: float
    source: str
    kind: str = REPRODUCED
    pinned: float | None = None
    pinned_atol: float | None = None
    pinned_rtol: float | None = None
    origin: str = field(default="", compare=False, repr=False)

    def __post_init__(self) -> None:
        problem = _row_problem(self)
        if problem:
            raise ValueError(f"{self.origin or self.label}: {problem}")

    @property
    def key(self) -> tuple[str, int, str]:
        """``(artefact, case, quantity)``, the key a result row is joined on."""
        return (self.artefact, self.case, self.quantity)

    @property
    def label(self) -> str:
        """``"<artefact> case <case> <quantity>"``, for messages."""
        return f"{self.artefact} case {self.case} {self.quantity}"

    @property
    def known_deviation(self) -> bool:
        """True if the row's kind is ``known deviation``."""
        return self.kind == KNOWN

    @property
    def tolerance(self) -> float:
        """Allowed absolute difference ``atol + rtol |value|``."""
        return self.atol + self.rtol * abs(self.value)

    def admits(self, value: float) -> bool:
        """True if ``value`` is within :attr:`tolerance` of the paper's value (whatever the kind).

        Parameters
        ----------
        value : float
            A reproduced value, in ``unit``.

        Returns
        -------
        bool
            ``|value - self.value| <= self.tolerance``.
        """
        return bool(abs(value - self.value) <= self.tolerance)

    @property
    def pinned_tolerance(self) -> float | None:
        """Allowed absolute move ``pinned_atol + pinned_rtol |pinned|`` (None unless pinned)."""
        if self.pinned is None or self.pinned_atol is None or self.pinned_rtol is None:
            return None
        return self.pinned_atol + self.pinned_rtol * abs(self.pinned)


def _row_problem(row: ExpectedRow) -> str | None:
    """What is wrong with ``row``, naming the field; None if nothing."""
    pins = {"pinned": row.pinned, "pinned_atol": row.pinned_atol, "pinned_rtol": row.pinned_rtol}
    if not row.artefact or not row.quantity or not row.source:
        return "artefact, quantity and source must be non-empty"
    if row.unit not in UNITS:
        return f"unit must be one of {sorted(UNITS)}; got {row.unit!r}"
    for name in ("value", "atol", "rtol"):
        if not math.isfinite(getattr(row, name)):
            return f"{name} must be finite; got {getattr(row, name)!r}"
    if row.atol < 0 or row.rtol < 0:
        return f"atol and rtol must be >= 0; got {row.atol}, {row.rtol}"
    if row.kind not in KINDS:
        return f"kind must be one of {', '.join(map(repr, KINDS))}; got {row.kind!r}"
    if row.unit == "verdict" and (row.value not in (0.0, 1.0) or row.atol or row.rtol):
        return "a verdict row needs value 0 or 1 and atol = rtol = 0"
    says_known = row.source.lower().startswith(KNOWN)
    if row.kind != KNOWN:
        if says_known:
            return (f"source starts with {KNOWN!r} but kind is {row.kind!r}: make the kind "
                    f"{KNOWN!r} (with pinned values) or reword the source")
        given = [name for name, v in pins.items() if v is not None]
        if given:
            return (f"{', '.join(given)} must be empty for kind {row.kind!r} (only a known "
                    "deviation is pinned)")
        return None
    if not row.source.startswith(f"{KNOWN}:"):
        return f"source of a known deviation must start with '{KNOWN}: <reason>'"
    unset = [name for name, v in pins.items() if v is None]
    if unset:
        return (f"{', '.join(unset)} must be set for a known deviation (the model's current "
                "value and the tolerance it is held to)")
    for name, v in pins.items():
        if not math.isfinite(v):
            return f"{name} must be finite; got {v!r}"
    if row.pinned_atol < 0 or row.pinned_rtol < 0:
        return (f"pinned_atol and pinned_rtol must be >= 0; got {row.pinned_atol}, "
                f"{row.pinned_rtol}")
    if row.unit == "verdict" and (row.pinned not in (0.0, 1.0) or row.pinned_atol
                                  or row.pinned_rtol):
        return "a verdict row is pinned to 0 or 1 with pinned_atol = pinned_rtol = 0"
    if abs(row.pinned - row.value) <= row.tolerance:
        return (f"pinned {row.pinned:.6g} is within the tolerance {row.tolerance:.3g} of the "
                f"paper's {row.value:.6g}: the row reproduces; make its kind {REPRODUCED!r}")
    return None


@dataclass(frozen=True)
class ResultRow:
    """One number reproduced by this project, in the paper's unit.

    Attributes
    ----------
    artefact : str
        The paper's figure, table or section the number belongs to.
    case : int
        The case number (0 for a number of no case).
    quantity : str
        The quantity's name.
    value : float
        The number in ``unit``.
    unit : str
        One of the result units (``Hz``, ``deg``, ``dB``, ``um``, ``1``, ``verdict``, ...).
    note : str
        Free text shown beside a failing row (a claim's numbers behind its verdict).
    """

    artefact: str
    case: int
    quantity: str
    value: float
    unit: str
    note: str = ""

    @property
    def key(self) -> tuple[str, int, str]:
        """``(artefact, case, quantity)``, the key an expected row is joined on."""
        return (self.artefact, self.case, self.quantity)


def output_dir(out_dir: Path | str | None = None) -> Path:
    """The build directory a notebook writes to: ``out_dir``, or ``build/`` when empty.

    Parameters
    ----------
    out_dir : pathlib.Path or str, optional
        The notebook's ``out_dir`` parameter (empty or None: the checkout's ``build/``).

    Returns
    -------
    pathlib.Path
        The folder, created if missing.

    Raises
    ------
    FileNotFoundError
        If ``out_dir`` is empty and no checkout is found.
    """
    path = Path(out_dir) if out_dir else build_dir()
    path.mkdir(parents=True, exist_ok=True)
    return path


def result(artefact: str, case: int, quantity: str, value: float, unit: str,
           note: str = "") -> ResultRow:
    """A validated :class:`ResultRow` (finite value, known unit).

    Parameters
    ----------
    artefact : str
        The paper's figure, table or section the number belongs to.
    case : int
        The case number (0 for a number of no case).
    quantity : str
        The quantity's name.
    value : float
        The number in ``unit``.
    unit : str
        One of the result units (``Hz``, ``deg``, ``dB``, ``um``, ``1``, ``verdict``, ``s``,
        ``rad/s``).
    note : str
        Free text shown beside the row.

    Returns
    -------
    ResultRow
        The row (``value`` as float, ``case`` as int).

    Raises
    ------
    ValueError
        If ``value`` is not finite or ``unit`` is not a result unit.
    """
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"result {artefact}/{case}/{quantity} is not finite: {value!r}")
    if unit not in UNITS:
        raise ValueError(f"unit must be one of {sorted(UNITS)}; got {unit!r}")
    return ResultRow(artefact, int(case), quantity, value, unit, note)


def margin_rows(artefact: str, case: int, omega_b: float, phase_margin: float,
                gain_margin: float, omega_c: float | None = None, note: str = ""
                ) -> list[ResultRow]:
    """Rows ``omega_b`` [Hz], ``pm`` [deg], ``gm`` [dB] (and ``omega_c`` [Hz]) of one case.

    Inputs in the library's units: rad/s, rad and a gain ratio.

    Parameters
    ----------
    artefact : str
        The artefact of the rows.
    case : int
        The case number.
    omega_b : float
        Open-loop crossover [rad/s].
    phase_margin : float
        Phase margin [rad].
    gain_margin : float
        Gain margin, as a ratio [-].
    omega_c : float, optional
        Closed-loop bandwidth [rad/s]; no row if None.
    note : str
        Note of every row.

    Returns
    -------
    list of ResultRow
        Three rows, or four with ``omega_c``.

    Raises
    ------
    ValueError
        If a value is not finite (an infinite gain margin included).
    """
    rows = [result(artefact, case, "omega_b", rad_to_hz(omega_b), "Hz", note),
            result(artefact, case, "pm", rad_to_deg(phase_margin), "deg", note),
            result(artefact, case, "gm", mag_to_db(gain_margin), "dB", note)]
    if omega_c is not None:
        rows.append(result(artefact, case, "omega_c", rad_to_hz(omega_c), "Hz", note))
    return rows


def claim(claim_id: str, holds: bool, detail: str, case: int = 0) -> ResultRow:
    """A claim of the paper checked by code: value 1 if it holds, 0 if not.

    Parameters
    ----------
    claim_id : str
        The claim's name (the row's quantity; the artefact is ``claim``).
    holds : bool
        The verdict.
    detail : str
        The numbers behind the verdict (the row's note).
    case : int
        The case the claim is about (0: none, or several).

    Returns
    -------
    ResultRow
        A row of unit ``verdict``.
    """
    return result("claim", case, claim_id, 1.0 if bool(holds) else 0.0, "verdict", detail)


def verdict_lines(rows: Iterable[ResultRow], *, case: bool = False, tag: str = "",
                  notes: bool = True) -> list[str]:
    """One line per claim row (unit ``verdict``) of ``rows``: its id, whether it holds, its note.

    The line is ``<quantity>: holds (<note>)`` or ``<quantity>: does NOT hold (<note>)``; rows
    of another unit are left out.

    Parameters
    ----------
    rows : iterable of ResultRow
        Result rows, claims among them (:func:`claim`).
    case : bool
        Start each line with ``case <case>`` and a space (claims checked per case).
    tag : str
        Words put in parentheses after the id (``pm_at_least_60deg (linear stage): ...``),
        e.g. the data a claim was checked on; none if empty.
    notes : bool
        End each line with the row's note in parentheses.

    Returns
    -------
    list of str
        The lines, in the order of ``rows``.

    Examples
    --------
    >>> rows = [claim("peak_below_6db", True, "peak 5.9 dB"),
    ...         result("Table VI", 1, "pm", 59.7, "deg"),
    ...         claim("pm_at_least_60deg", False, "PM 59.7 deg", case=1)]
    >>> print_verdicts(rows)
    peak_below_6db: holds (peak 5.9 dB)
    pm_at_least_60deg: does NOT hold (PM 59.7 deg)
    >>> verdict_lines(rows[2:], case=True, tag="linear stage", notes=False)
    ['case 1 pm_at_least_60deg (linear stage): does NOT hold']
    """
    lines = []
    for r in rows:
        if r.unit != "verdict":
            continue
        head = (f"case {r.case} " if case else "") + r.quantity + (f" ({tag})" if tag else "")
        lines.append(f"{head}: {'holds' if r.value else 'does NOT hold'}"
                     + (f" ({r.note})" if notes else ""))
    return lines


def print_verdicts(rows: Iterable[ResultRow], *, case: bool = False, tag: str = "",
                   notes: bool = True) -> None:
    """Print :func:`verdict_lines` of ``rows``, one a line (the notebooks' verdicts).

    Parameters
    ----------
    rows : iterable of ResultRow
        Result rows, claims among them; rows of another unit than ``verdict`` print nothing.
    case : bool
        Start each line with ``case <case>`` and a space.
    tag : str
        Words put in parentheses after the claim's id; none if empty.
    notes : bool
        End each line with the row's note in parentheses.
    """
    for line in verdict_lines(rows, case=case, tag=tag, notes=notes):
        print(line)


def _parse_float(text: str, what: str) -> float:
    """A cell as a plain decimal number (``float`` would also take ``1_0``, ``inf``, ``nan``):
    the compare command reads results files a user may pass (``--build DIR``)."""
    try:
        return decimal_number(text)
    except ValueError as exc:
        raise ValueError(f"{what}: not a number: {exc}") from None


def _read_csv(path: Path, header: Sequence[str]) -> list[tuple[int, dict[str, str]]]:
    if not path.is_file():
        raise FileNotFoundError(f"no such file: {path}")
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            if tuple(reader.fieldnames or ()) != tuple(header):
                raise ValueError(f"{path}: header must be {','.join(header)}; got "
                                 f"{reader.fieldnames}")
            rows = [(i + 2, r) for i, r in enumerate(reader)]
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start}: {exc.reason})") from None
    if not rows:
        raise ValueError(f"{path}: no rows")
    for line, r in rows:
        if None in r or any(v is None for v in r.values()):
            raise ValueError(f"{path}:{line}: wrong number of fields")
    return rows


def _parse_case(text: str, where: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{where}: case must be an integer; got {text!r}") from None


def _parse_optional(text: str, what: str) -> float | None:
    """A number, or None for an empty field."""
    return None if not text.strip() else _parse_float(text, what)


def load_expected(stem: str, expected: Path | str | None = None) -> tuple[ExpectedRow, ...]:
    """Read and validate ``expected/<stem>.csv``.

    Parameters
    ----------
    stem : str
        The notebook stem.
    expected : path, optional
        The folder holding the file; default ``expected/`` of the checkout.

    Returns
    -------
    tuple of ExpectedRow
        In file order; each row's ``origin`` is ``<path>:<line>``.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If the header, a number, a unit, a kind, a tolerance or a pinned value is malformed
        or inconsistent, or a key repeats (the message names the file, the line and the field).
    """
    path = Path(expected or expected_dir()) / f"{stem}.csv"
    out: dict[tuple[str, int, str], ExpectedRow] = {}
    for line, r in _read_csv(path, EXPECTED_HEADER):
        where = f"{path}:{line}"
        row = ExpectedRow(
            r["artefact"].strip(), _parse_case(r["case"], where), r["quantity"].strip(),
            _parse_float(r["value"], f"{where} value"), r["unit"].strip(),
            _parse_float(r["atol"], f"{where} atol"), _parse_float(r["rtol"], f"{where} rtol"),
            r["source"].strip(), r["kind"].strip(),
            _parse_optional(r["pinned"], f"{where} pinned"),
            _parse_optional(r["pinned_atol"], f"{where} pinned_atol"),
            _parse_optional(r["pinned_rtol"], f"{where} pinned_rtol"),
            origin=where,
        )
        if row.key in out:
            raise ValueError(f"{where}: duplicate key {row.key}")
        out[row.key] = row
    return tuple(out.values())


def write_results(stem: str, rows: Iterable[ResultRow], out_dir: Path | str | None = None
                  ) -> Path:
    """Write ``<out_dir>/results/<stem>.csv`` (``out_dir`` defaults to ``build/``).

    The file is written to a temporary name and renamed: an interrupted write
    leaves the file already there (or none), never half a file.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    rows : iterable of ResultRow
        The rows, written in order.
    out_dir : pathlib.Path or str, optional
        The build folder (default: the checkout's ``build/``).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        If two rows share a key.
    """
    rows = list(rows)
    keys = [r.key for r in rows]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(f"duplicate result key {dup}")
    path = Path(out_dir or build_dir()) / "results" / f"{stem}.csv"
    with atomic_open(path, newline="") as fh:
        w = csv.writer(fh)
        w.writerow(RESULT_HEADER)
        for r in rows:
            w.writerow([r.artefact, r.case, r.quantity, repr(r.value), r.unit, r.note])
    return path


def read_results(path: Path | str) -> tuple[ResultRow, ...]:
    """Read a results CSV written by :func:`write_results`.

    Parameters
    ----------
    path : pathlib.Path or str
        The CSV file.

    Returns
    -------
    tuple of ResultRow
        In file order.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If the header, a case, a number or a unit is malformed, or the file has no rows.
    """
    path = Path(path)
    out = []
    for line, r in _read_csv(path, RESULT_HEADER):
        where = f"{path}:{line}"
        out.append(result(r["artefact"], _parse_case(r["case"], where), r["quantity"],
                          _parse_float(r["value"], f"{where} value"), r["unit"], r["note"]))
    return tuple(out)


def _show(value: float, unit: str) -> str:
    """A value with its unit for messages (a verdict as ``1 (holds)`` / ``0 (does not hold)``)."""
    if unit == "verdict":
        return f"{value:g} ({'holds' if value else 'does not hold'})"
    return f"{value:.6g}" if unit == "1" else f"{value:.6g} {unit}"


@dataclass(frozen=True)
class ComparisonRow:
    """One expected row beside its reproduction, with its verdict (one of :data:`VERDICTS`).

    Attributes
    ----------
    expected : ExpectedRow
        The paper's number.
    reproduced : float or None
        The result's value (None when missing).
    note : str
        The result's note.
    verdict : str
        One of :data:`VERDICTS`.
    """

    expected: ExpectedRow
    reproduced: float | None
    note: str
    verdict: str

    @property
    def difference(self) -> float | None:
        """``reproduced - value`` (None when missing)."""
        return None if self.reproduced is None else self.reproduced - self.expected.value

    @property
    def moved(self) -> float | None:
        """``reproduced - pinned`` of a known deviation (None when missing or not pinned)."""
        if self.reproduced is None or self.expected.pinned is None:
            return None
        return self.reproduced - self.expected.pinned

    @property
    def failed(self) -> bool:
        """True if the verdict is a failing one (``FAILING``)."""
        return self.verdict in FAILING

    def message(self) -> str:
        """One line naming the row, the paper's value, ours and why the verdict is what it is.

        Returns
        -------
        str
            The line, starting with the verdict.
        """
        e, u = self.expected, self.expected.unit
        where = f" ({e.origin})" if e.origin else ""
        paper = f"paper {_show(e.value, u)}"
        pinned = ("" if e.pinned is None else f", pinned {_show(e.pinned, u)}"
                  + (f" +- {e.pinned_tolerance:.3g}" if e.pinned_tolerance else ""))
        if self.reproduced is None:
            return (f"missing: {e.label} [{e.kind}]: no result row ({paper}{pinned}); the "
                    f"notebook did not write it{where}")
        ours = f"reproduced {_show(self.reproduced, u)}"
        if self.verdict == PASS:
            return (f"pass: {e.label} [{e.kind}]: {paper}, {ours}, within {e.tolerance:.3g}")
        if self.verdict == FAIL:
            return (f"FAIL: {e.label} [{e.kind}]: {paper}, {ours}: difference "
                    f"{self.difference:+.3g} exceeds the tolerance {e.tolerance:.3g}{where}")
        if self.verdict == UNCHANGED:
            return (f"known deviation, unchanged: {e.label}: {paper}{pinned}, {ours}")
        if self.verdict == MOVED:
            return (f"MOVED: {e.label} [known deviation]: {paper}{pinned}, {ours}: moved by "
                    f"{self.moved:+.3g}, beyond the pinned tolerance; find the cause, or re-pin "
                    f"the row (pinned column){where}")
        if self.verdict == RECOVERED:
            return (f"RECOVERED: {e.label} [known deviation]: {paper}, {ours}{pinned}: now "
                    f"within the paper's tolerance {e.tolerance:.3g}; reclassify the row as kind "
                    f"{REPRODUCED!r} (empty pinned columns, source without "
                    f"'{KNOWN}:'){where}")
        return f"{self.verdict}: {e.label}: {paper}, {ours}"


@dataclass(frozen=True)
class Summary:
    """Row counts of one or more comparisons by kind and verdict, and the stems not compared.

    Attributes
    ----------
    counts : tuple of (kind, verdict, n)
        Non-zero counts, in the order of :data:`KINDS` and :data:`VERDICTS`.
    errors : tuple of (stem, message)
        Stems that could not be compared at all (no results file, a malformed file, a unit
        mismatch): no row of theirs is counted.

    Raises
    ------
    ValueError
        If a count's kind is not one of :data:`KINDS` or its verdict not one of
        :data:`VERDICTS`.

    Examples
    --------
    >>> s = Summary.of([])
    >>> s.ok, s.total()
    (True, 0)
    """

    counts: tuple[tuple[str, str, int], ...] = ()
    errors: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        merged: dict[tuple[str, str], int] = {}
        for kind, verdict, n in self.counts:
            if kind not in KINDS or verdict not in VERDICTS:
                raise ValueError(f"kind must be one of {KINDS} and verdict one of {VERDICTS}; "
                                 f"got {kind!r}, {verdict!r}")
            merged[kind, verdict] = merged.get((kind, verdict), 0) + int(n)
        order = sorted((k for k, n in merged.items() if n),
                       key=lambda k: (KINDS.index(k[0]), VERDICTS.index(k[1])))
        object.__setattr__(self, "counts", tuple((k, v, merged[k, v]) for k, v in order))
        object.__setattr__(self, "errors", tuple((str(s), str(m)) for s, m in self.errors))

    @classmethod
    def of(cls, rows: Iterable[ComparisonRow]) -> Summary:
        """Count compared rows.

        Parameters
        ----------
        rows : iterable of ComparisonRow
            The rows.

        Returns
        -------
        Summary
            Their counts by kind and verdict, no stem error.
        """
        tally: dict[tuple[str, str], int] = {}
        for r in rows:
            key = (r.expected.kind, r.verdict)
            tally[key] = tally.get(key, 0) + 1
        return cls(tuple((k, v, n) for (k, v), n in tally.items()))

    def count(self, kind: str | None = None, verdict: str | None = None) -> int:
        """Rows of ``kind`` (any if None) with ``verdict`` (any if None).

        Parameters
        ----------
        kind : str, optional
            One of :data:`KINDS`.
        verdict : str, optional
            One of :data:`VERDICTS`.

        Returns
        -------
        int
            The count.
        """
        return sum(n for k, v, n in self.counts
                   if (kind is None or k == kind) and (verdict is None or v == verdict))

    def total(self, kind: str | None = None) -> int:
        """Rows of ``kind`` (all rows if None).

        Parameters
        ----------
        kind : str, optional
            One of :data:`KINDS`.

        Returns
        -------
        int
            The count.
        """
        return self.count(kind)

    def passed(self, kind: str | None = None) -> int:
        """Rows of ``kind`` that pass (``pass``, or ``unchanged`` for a known deviation).

        Parameters
        ----------
        kind : str, optional
            One of :data:`KINDS` (all rows if None).

        Returns
        -------
        int
            The count.
        """
        return sum(n for k, v, n in self.counts if (kind is None or k == kind) and
                   v not in FAILING)

    def failed(self, kind: str | None = None) -> int:
        """Rows of ``kind`` that fail (``FAIL``, ``missing``, ``MOVED`` or ``RECOVERED``).

        Parameters
        ----------
        kind : str, optional
            One of :data:`KINDS` (all rows if None).

        Returns
        -------
        int
            The count.
        """
        return self.total(kind) - self.passed(kind)

    def by_kind(self) -> dict[str, dict[str, int]]:
        """``{kind: {verdict: n}}`` for every kind of :data:`KINDS` (empty dict if none).

        Returns
        -------
        dict
            The non-zero counts of each kind by verdict.
        """
        out: dict[str, dict[str, int]] = {k: {} for k in KINDS}
        for k, v, n in self.counts:
            out[k][v] = n
        return out

    @property
    def ok(self) -> bool:
        """No failing row and no stem error."""
        return self.failed() == 0 and not self.errors

    def __add__(self, other: Summary) -> Summary:
        if not isinstance(other, Summary):
            return NotImplemented
        return Summary(self.counts + other.counts, self.errors + other.errors)

    def with_error(self, stem: str, message: str) -> Summary:
        """This summary with one more stem that could not be compared.

        Parameters
        ----------
        stem : str
            The stem.
        message : str
            Why it could not be compared.

        Returns
        -------
        Summary
            A new summary (this one is unchanged).
        """
        return Summary(self.counts, self.errors + ((stem, message),))

    def line(self, every_kind: bool = True, targets: bool = False) -> str:
        """The summary in words.

        E.g. ``142 of 142 published results reproduced within tolerance; 93 of 93 design inputs
        transcribed; 51 of 51 known deviations unchanged``, with the failing rows of a kind by
        verdict in parentheses (``(1 FAIL, 2 missing)``), then the stems not compared.
        ``every_kind=False`` leaves out the kinds without rows; ``targets=True`` (the library's
        examples, :data:`EXAMPLE_STEMS`) counts the ``reproduced`` rows as the notebook's own
        targets met (``58 of 58 own targets met``), not as published results.

        Parameters
        ----------
        every_kind : bool
            Name every kind of :data:`KINDS`, those without rows too.
        targets : bool
            Word the ``reproduced`` rows as a library example's own targets.

        Returns
        -------
        str
            The line (``no rows`` if there is nothing to say).
        """
        parts = []
        for kind in KINDS:
            if not every_kind and not self.total(kind):
                continue
            noun, done = _TARGET_WORDS if targets and kind == REPRODUCED else _KIND_WORDS[kind]
            bad = [f"{n} {v}" for k, v, n in self.counts if k == kind and v in FAILING]
            parts.append(f"{self.passed(kind)} of {self.total(kind)} {noun} {done}"
                         + (f" ({', '.join(bad)})" if bad else ""))
        if self.errors:
            parts.append(f"{len(self.errors)} stem(s) not compared (error): "
                         + ", ".join(s for s, _ in self.errors))
        return "; ".join(parts) or "no rows"


@dataclass(frozen=True)
class Comparison:
    """All rows of one or more stems; ``ok`` when none fails (see ``FAILING``).

    Attributes
    ----------
    rows : tuple of ComparisonRow
        The compared rows.
    """

    rows: tuple[ComparisonRow, ...]

    @property
    def failures(self) -> tuple[ComparisonRow, ...]:
        """The failing rows, in order."""
        return tuple(r for r in self.rows if r.failed)

    @property
    def of_examples(self) -> bool:
        """True if every row comes from a library example's targets (:data:`EXAMPLE_STEMS`).

        Its summary then counts them as targets met, not as published results reproduced.
        """
        stems = {Path(r.expected.origin.rsplit(":", 1)[0]).stem for r in self.rows}
        return bool(self.rows) and stems <= set(EXAMPLE_STEMS)

    @property
    def ok(self) -> bool:
        """True if no row fails."""
        return not self.failures

    def counts(self) -> dict[str, int]:
        """Rows by verdict (every kind together); :meth:`summary` splits them by kind.

        Returns
        -------
        dict of str to int
            ``{verdict: n}`` of the verdicts present.
        """
        out: dict[str, int] = {}
        for r in self.rows:
            out[r.verdict] = out.get(r.verdict, 0) + 1
        return out

    def summary(self) -> Summary:
        """Rows counted by kind and verdict.

        Returns
        -------
        Summary
            The counts.
        """
        return Summary.of(self.rows)

    def table(self) -> str:
        """Side-by-side text table, failing rows first, then notes and the summary line.

        Returns
        -------
        str
            The table, one row per line.
        """
        order = {v: i for i, v in enumerate(VERDICTS)}
        rows = sorted(self.rows, key=lambda r: (order.get(r.verdict, 9), r.expected.key))
        head = ("artefact", "case", "quantity", "kind", "unit", "paper", "tolerance",
                "reproduced", "difference", "pinned", "verdict")
        lines = [head]
        for r in rows:
            e = r.expected
            pinned = ("-" if e.pinned is None else f"{e.pinned:.6g}" if not e.pinned_tolerance
                      else f"{e.pinned:.6g}+-{e.pinned_tolerance:.3g}")
            lines.append((e.artefact, str(e.case), e.quantity, e.kind, e.unit, f"{e.value:.6g}",
                          f"{e.tolerance:.3g}",
                          "-" if r.reproduced is None else f"{r.reproduced:.6g}",
                          "-" if r.difference is None else f"{r.difference:+.3g}",
                          pinned, r.verdict))
        widths = [max(len(x[i]) for x in lines) for i in range(len(head))]
        text = ["  ".join(c.ljust(w) for c, w in zip(x, widths, strict=True)).rstrip()
                for x in lines]
        text.insert(1, "  ".join("-" * w for w in widths))
        notes = []
        for r in rows:
            if r.verdict == PASS:
                continue
            notes.append(f"  {r.message()}")
            if r.expected.known_deviation:
                notes.append(f"      reason: {r.expected.source.removeprefix(KNOWN + ':').strip()}")
            elif r.note:
                notes.append(f"      note: {r.note}")
        return "\n".join(text + ([" notes:"] + notes if notes else [])
                         + [f" {self.summary().line(every_kind=False, targets=self.of_examples)}"])

    def failure_report(self) -> str:
        """One line per failing row (:meth:`ComparisonRow.message`); empty when ``ok``.

        Returns
        -------
        str
            The lines.
        """
        return "\n".join(r.message() for r in self.failures)

    def raise_on_mismatch(self) -> None:
        """Print the table and raise ``AssertionError`` naming each failing row.

        Raises
        ------
        AssertionError
            If a row fails; the message names each failing row with the paper's value, the
            reproduced one (and the pinned one for a known deviation) and the verdict.
        """
        print(self.table())
        if not self.ok:
            raise AssertionError(f"{len(self.failures)} row(s) do not reproduce "
                                 f"({self.summary().line(targets=self.of_examples)}):\n"
                                 + self.failure_report())


def _verdict(e: ExpectedRow, value: float) -> str:
    within = e.admits(value)
    if not e.known_deviation:
        return PASS if within else FAIL
    if within:
        return RECOVERED
    return UNCHANGED if abs(value - e.pinned) <= e.pinned_tolerance else MOVED


def compare(expected: Iterable[ExpectedRow], results: Iterable[ResultRow]) -> Comparison:
    """Join expected rows with results on their key and give each a verdict.

    A reproduced or input row passes within its tolerance of the paper's value
    (else ``FAIL``). A known deviation passes (``known deviation``) within its
    pinned tolerance of its pinned value (``unchanged``); it is ``RECOVERED`` if it is within
    the paper's tolerance (checked first) and ``MOVED`` otherwise. A row
    without a result is ``missing``, whatever its kind.

    Parameters
    ----------
    expected : iterable of ExpectedRow
        The paper's rows.
    results : iterable of ResultRow
        The reproduced rows (those without an expected row are left out).

    Returns
    -------
    Comparison
        One row per expected row, in its order.

    Raises
    ------
    ValueError
        If a result's unit differs from the expected row's.
    """
    got: Mapping[tuple[str, int, str], ResultRow] = {r.key: r for r in results}
    rows = []
    for e in expected:
        r = got.get(e.key)
        if r is None:
            rows.append(ComparisonRow(e, None, "", MISSING))
            continue
        if r.unit != e.unit:
            where = f" ({e.origin})" if e.origin else ""
            raise ValueError(f"unit mismatch for {e.key}: expected {e.unit!r}, result "
                             f"{r.unit!r}{where}")
        rows.append(ComparisonRow(e, r.value, r.note, _verdict(e, r.value)))
    return Comparison(tuple(rows))


def compare_stem(stem: str, out_dir: Path | str | None = None,
                 expected: Path | str | None = None) -> Comparison:
    """Compare ``<out_dir>/results/<stem>.csv`` with ``expected/<stem>.csv``.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    out_dir : pathlib.Path or str, optional
        The build folder (default: the checkout's ``build/``).
    expected : pathlib.Path or str, optional
        The folder of the expected files (default: the checkout's ``expected/``).

    Returns
    -------
    Comparison
        The stem's rows.

    Raises
    ------
    FileNotFoundError
        If either file is missing.
    ValueError
        If either file is malformed, or a unit differs.
    """
    path = Path(out_dir or build_dir()) / "results" / f"{stem}.csv"
    if not path.is_file():
        raise FileNotFoundError(f"no results for {stem!r} at {path}: run its notebook first")
    return compare(load_expected(stem, expected), read_results(path))


def count_within(expected: Iterable[ExpectedRow],
                 values: Mapping[tuple[str, int, str], float]) -> tuple[int, int]:
    """How many of ``values`` lie within the paper's tolerance of their expected rows.

    Each value is joined with the expected row of its key ``(artefact, case, quantity)`` and
    counted when :meth:`ExpectedRow.admits` it: within ``atol + rtol |value|`` of the paper's
    value, whatever the row's kind (a known deviation is counted against the paper's value,
    not its pinned one). Expected rows without a value are not counted; leave out of
    ``values`` what is not to be counted (e.g. the cells a model was calibrated on).

    Parameters
    ----------
    expected : iterable of ExpectedRow
        The paper's rows (:func:`load_expected`), a superset of the keys of ``values``.
    values : mapping of (str, int, str) to float
        Reproduced values by key, in each row's unit.

    Returns
    -------
    tuple of int
        ``(n_within, n)``: the values within tolerance, and the values counted
        (``len(values)``).

    Raises
    ------
    KeyError
        If a key of ``values`` has no expected row (the message names it).

    Examples
    --------
    >>> rows = [ExpectedRow("Table VI", k, "omega_b", 300.0, "Hz", 0.0, 0.03, "Table VI")
    ...         for k in (1, 2, 3)]
    >>> count_within(rows, {("Table VI", 1, "omega_b"): 305.0,
    ...                     ("Table VI", 2, "omega_b"): 315.0})
    (1, 2)
    """
    by_key = {e.key: e for e in expected}
    missing = [k for k in values if k not in by_key]
    if missing:
        raise KeyError(f"no expected row for {missing[0]}"
                       + (f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""))
    return sum(by_key[k].admits(v) for k, v in values.items()), len(values)


def paper_stems() -> list[str]:
    """Stems of ``expected/`` that hold the paper's values: all but :data:`EXAMPLE_STEMS`.

    Returns
    -------
    list of str
        The stems, sorted.

    Raises
    ------
    FileNotFoundError
        If no checkout is found.
    """
    return sorted(x.stem for x in expected_dir().glob("*.csv") if x.stem not in EXAMPLE_STEMS)


def compare_stems(stems: Sequence[str] = (), build: Path | str | None = None) -> int:
    """Print the comparison of every (or the named) stem; 1 on a mismatch.

    Each stem's table ends with its summary line; the grand total follows, and
    on a mismatch every failing row (FAIL, missing, MOVED, RECOVERED) and every
    stem that could not be compared (error) is listed. The command line is
    :mod:`resetlab.paper.compare`'s.

    Parameters
    ----------
    stems : sequence of str
        Notebook stems; empty: the paper's (every ``expected/*.csv`` but the library's
        examples).
    build : path, optional
        Build directory holding ``results/``; default ``build/`` of the checkout.

    Returns
    -------
    int
        The exit status: 0 if every row passes, 1 otherwise.
    """
    build = build or build_dir()
    stems = list(stems) or paper_stems()
    total = Summary()
    failing: list[tuple[str, ComparisonRow]] = []
    for stem in stems:
        print(f"\n== {stem} ==")
        try:
            cmp = compare_stem(stem, build)
        except (FileNotFoundError, ValueError) as exc:
            print(f"error: {exc}")
            total = total.with_error(stem, str(exc))
            continue
        print(cmp.table())
        total += cmp.summary()
        failing += [(stem, r) for r in cmp.failures]
    examples = all(stem in EXAMPLE_STEMS for stem in stems)
    print(f"\n== total: {len(stems)} stem(s) ==\n"
          f"{total.line(every_kind=not examples, targets=examples)}")
    if total.ok:
        print("every target of the library's examples is met" if examples else
              "all published results reproduce, all design inputs are transcribed and every "
              "known deviation is unchanged")
        return 0
    print(f"MISMATCH: {total.failed()} failing row(s), {len(total.errors)} stem error(s):")
    for stem, r in failing:
        print(f"  {stem}: {r.message()}")
    for stem, message in total.errors:
        print(f"  {stem}: error: {message}")
    return 1

