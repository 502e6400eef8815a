"""Files: written by rename for every writer, and a user's files read with clear errors.

A file is written under a temporary name beside it and renamed over it when complete, so an
interrupted write (Ctrl-C, a full disk, an exception while formatting) leaves the previous
file or none, never half of one. Written by hand: the standard library renames atomically
(:meth:`pathlib.Path.replace`) but has no writer that does it.

Every reader of a user's file (a controller spec, a loop, a plant, a frequency-response
CSV) reads it with :func:`read_user_text` (bounded size, UTF-8, a bad byte named by its
offset), parses JSON with :func:`parse_json` (nesting bounded without recursion) and a CSV
cell with :func:`decimal_number` (plain decimal syntax only), so each refuses a bad file
with a message naming the file rather than a bare ``UnicodeDecodeError``,
``RecursionError`` or a number Python's ``float`` reads and no data file means (``1_0``).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

import numpy as np
from numpy.typing import NDArray

__all__ = ["atomic_open", "write_text", "MAX_FILE_BYTES", "MAX_JSON_DEPTH", "MAX_INT_DIGITS",
           "FileContentError", "read_user_text", "json_depth", "parse_json", "decimal_number",
           "decimal_numbers"]


@contextmanager
def atomic_open(path: str | Path, *, newline: str | None = None) -> Iterator[TextIO]:
    """Open ``path`` for writing text (UTF-8) by rename: complete on exit, or not at all.

    The parent folder is made if missing. On an exception inside the ``with`` block the
    temporary file is removed and ``path`` left as it was.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (replaced when complete).
    newline : str, optional
        As for :func:`open` (``""`` for the csv module).

    Yields
    ------
    file object
        The temporary file, open for writing.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from resetlab._files import atomic_open
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a" / "out.txt"
    >>> with atomic_open(p) as fh:
    ...     _ = fh.write("done\\n")
    >>> p.read_text()
    'done\\n'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        with tmp.open("w", encoding="utf-8", newline=newline) as fh:
            yield fh
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` by rename (:func:`atomic_open`).

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write.
    text : str
        Its whole contents.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    with atomic_open(path) as fh:
        fh.write(text)
    return Path(path)


# -- reading a user's file ---------------------------------------------------------------------
#: Largest file a reader takes [bytes] unless it says otherwise: 64 MiB, some 1.5 million rows
#: of a frequency-response CSV (a sine sweep has hundreds to thousands), read and parsed in a
#: few seconds; a larger file is refused before it is read rather than filling the memory.
MAX_FILE_BYTES = 64 * 2**20
#: Deepest nesting of lists and objects a JSON file may have: the library's files nest at
#: most 5 levels (a loop's ``reset.A_R[i][j]``); Python's parser recurses per level, and
#: 100000 levels overflow its stack (a ``RecursionError`` naming nothing).
MAX_JSON_DEPTH = 64
#: Longest integer literal read as an integer [digits], for the field checks to compare it
#: exactly with their bounds and name its size; a longer one is read as a float (+-inf),
#: which they refuse as not finite (Python refuses to convert integers of more than 4300
#: digits, with a ValueError naming nothing).
MAX_INT_DIGITS = 4000

_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"')
_TOKEN = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"|[\[\]{}]')
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_DECIMALS = re.compile(rf"{_DECIMAL.pattern}(?:\n{_DECIMAL.pattern})*", re.ASCII)


class FileContentError(ValueError):
    """A file that cannot be read as what it should be: not UTF-8, too large or too deep.

    A ``ValueError`` whose message starts with the file: ``"<path>: <reason>"``.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    reason : str
        What is wrong and what is allowed.

    Attributes
    ----------
    path : str
        The file, as given.
    reason : str
        The message without the file.
    """

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path, self.reason = str(path), reason
        super().__init__(f"{self.path}: {reason}" if self.path else reason)

    def __reduce__(self):
        return type(self), (self.path, self.reason)


def _line_column(data: bytes, offset: int) -> tuple[int, int]:
    """1-based line and column (in bytes) of ``offset`` in ``data``."""
    line = data.count(b"\n", 0, offset) + 1
    return line, offset - (data.rfind(b"\n", 0, offset) + 1) + 1


def read_user_text(path: str | Path, what: str, *, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The text of a user's file, UTF-8 (a leading byte-order mark dropped), or a clear error.

    The size is checked before the file is read, and a byte that is not UTF-8 is named by
    its offset, line and column (a bare ``UnicodeDecodeError`` names no file).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    what : str
        What the file holds, for the messages (``"controller spec"``: "no controller spec
        at ...").
    max_bytes : int
        The largest size taken [bytes].

    Returns
    -------
    str
        The decoded text.

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file.
    FileContentError
        A ``ValueError`` naming the file: larger than ``max_bytes``, or not UTF-8.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from resetlab._files import read_user_text
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.csv"
    >>> _ = p.write_bytes(b"f_hz\\n10\\n\\xe9\\n")  # Latin-1, not UTF-8
    >>> read_user_text(p, "data")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    resetlab._files.FileContentError: .../g.csv: not UTF-8 text: byte 0xe9 at offset 8 (line 3, ...
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no {what} at {path}")
    size = path.stat().st_size
    if size > max_bytes:
        raise FileContentError(path, f"{size} bytes; a {what} file is read up to {max_bytes} "
                                     f"bytes ({max_bytes / 2**20:g} MiB)")
    with path.open("rb") as fh:
        data = fh.read(max_bytes + 1)  # a file that grew since: still bounded
    if len(data) > max_bytes:
        raise FileContentError(path, f"more than {max_bytes} bytes; a {what} file is read up "
                                     f"to {max_bytes} bytes ({max_bytes / 2**20:g} MiB)")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line, col = _line_column(data, exc.start)
        raise FileContentError(path, f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset "
                                     f"{exc.start} (line {line}, column {col}) cannot be "
                                     f"decoded ({exc.reason}); save the file as UTF-8") from None


def json_depth(text: str) -> int:
    """The deepest nesting of lists and objects in JSON text, measured without recursion.

    Brackets inside strings are not counted. The text need not be valid JSON (an
    unterminated string's brackets count).

    Parameters
    ----------
    text : str
        The JSON text.

    Returns
    -------
    int
        0 for a scalar, 1 for ``[1, 2]``, 2 for ``{"a": [1]}``.

    Examples
    --------
    >>> from resetlab._files import json_depth
    >>> json_depth('{"a": [[1], "]]]"], "b": {}}')
    3
    """
    if text.count("[") + text.count("{") == 0:
        return 0
    data = _STRING.sub('""', text).encode("utf-8")
    depth, deepest = 0, 0
    for start in range(0, len(data), 2**22):  # in blocks of 4 MiB: memory bounded
        codes = np.frombuffer(data, dtype=np.uint8, count=min(2**22, len(data) - start),
                              offset=start)
        steps = (((codes == 91) | (codes == 123)).astype(np.int32)  # [ {
                 - ((codes == 93) | (codes == 125)))  # ] }
        level = depth + np.cumsum(steps)
        deepest, depth = max(deepest, int(level.max())), int(level[-1])
    return deepest


def _deep_offset(text: str, limit: int) -> int:
    """Offset in ``text`` of the first bracket that opens level ``limit + 1``."""
    depth = 0
    for m in _TOKEN.finditer(text):
        token = m.group()
        if token in "[{":
            depth += 1
            if depth > limit:
                return m.start()
        elif token in "]}":
            depth -= 1
    return len(text)


def _json_int(text: str) -> int | float:
    return int(text) if len(text.lstrip("-")) <= MAX_INT_DIGITS else float(text)


def parse_json(text: str, *, object_pairs_hook: Callable | None = None,
               parse_constant: Callable | None = None, max_depth: int = MAX_JSON_DEPTH
               ) -> object:
    """JSON text parsed, its nesting bounded first (measured without recursion).

    Integers of more than :data:`MAX_INT_DIGITS` digits are read as floats (``+-inf``), so
    that a field check refuses them by name; every other number as :func:`json.loads` reads
    it.

    Parameters
    ----------
    text : str
        The JSON text.
    object_pairs_hook, parse_constant : callable, optional
        As for :func:`json.loads` (an exception they raise goes through as it is).
    max_depth : int
        The deepest nesting of lists and objects taken.

    Returns
    -------
    object
        The parsed value.

    Raises
    ------
    ValueError
        With the reason alone (the caller names the file): not valid JSON (the position
        given), or nested deeper than ``max_depth`` (the line and column given).

    Examples
    --------
    >>> from resetlab._files import parse_json
    >>> parse_json('{"k_p": 1.5}')
    {'k_p': 1.5}
    >>> parse_json("[" * 100 + "]" * 100)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: lists and objects nested 100 levels deep (level 65 opens at line 1, ...
    """
    depth = json_depth(text)
    if depth > max_depth:
        at = _deep_offset(text, max_depth)
        line = text.count("\n", 0, at) + 1
        col = at - (text.rfind("\n", 0, at) + 1) + 1
        raise ValueError(f"lists and objects nested {depth} levels deep (level {max_depth + 1} "
                         f"opens at line {line}, column {col}); at most {max_depth} are allowed")
    try:
        return json.loads(text, object_pairs_hook=object_pairs_hook,
                          parse_constant=parse_constant, parse_int=_json_int)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not valid JSON ({exc})") from None
    except RecursionError:  # not reached below max_depth; kept as a clear error regardless
        raise ValueError(f"lists and objects nested too deeply; at most {max_depth} are "
                         "allowed") from None


def decimal_number(text: str) -> float:
    """A plain decimal number (``12``, ``-0.5``, ``1.5e-3``), finite, or a clear error.

    Python's ``float`` also takes ``1_0``, ``inf``, ``nan`` and digits of other scripts
    (Arabic-Indic, full-width); a data file's number is none of those. Whitespace around
    the number is allowed.

    Parameters
    ----------
    text : str
        The cell.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        With the reason alone (the caller names the file, line and column): not of that
        syntax, or beyond the largest double (``1e999``).

    Examples
    --------
    >>> from resetlab._files import decimal_number
    >>> decimal_number(" -1.5e3 ")
    -1500.0
    >>> decimal_number("1_0")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: '1_0' is not a finite number in plain decimal notation (digits, ...
    """
    cell = text.strip()
    if not _DECIMAL.fullmatch(cell):
        raise ValueError(f"{cell!r} is not a finite number in plain decimal notation (digits, "
                         f"an optional sign, decimal point and exponent: 12, -0.5, 1.5e-3)")
    value = float(cell)
    if not math.isfinite(value):
        raise ValueError(f"{cell!r} is not a finite number: beyond the largest double, 1.8e308")
    return value


def decimal_numbers(cells: Sequence[str]) -> NDArray[np.float64] | None:
    """Many cells at once, as :func:`decimal_number` reads one: floats, or None if any is bad.

    One regular-expression match and one conversion for the whole column (a file of 10^5
    rows is read in a fraction of a second); on None, read the cells one by one with
    :func:`decimal_number` for the message naming the first bad one.

    Parameters
    ----------
    cells : sequence of str
        The cells (of one column).

    Returns
    -------
    ndarray of float or None
        The numbers, all finite; None if a cell is not a plain decimal number or not finite.

    Examples
    --------
    >>> from resetlab._files import decimal_numbers
    >>> decimal_numbers(["1", " 2.5 ", "-3e2"]).tolist(), decimal_numbers(["1", "1_0"])
    ([1.0, 2.5, -300.0], None)
    """
    stripped = [c.strip() for c in cells]
    if not stripped:
        return np.zeros(0)
    if any("\n" in c for c in stripped) or not _DECIMALS.fullmatch("\n".join(stripped)):
        return None
    values = np.array(stripped, dtype=float)
    return values if np.all(np.isfinite(values)) else None
