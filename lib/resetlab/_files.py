"""Files written by rename, for every writer of the library and the suite.

A file is written under a temporary name beside it and renamed over it when complete, so an
interrupted write (Ctrl-C, a full disk, an exception while formatting) leaves the previous
file or none, never half of one. Written by hand: the standard library renames atomically
(:meth:`pathlib.Path.replace`) but has no writer that does it.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

__all__ = ["atomic_open", "write_text"]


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
