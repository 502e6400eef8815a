"""``python -m resetlab.paper.compare [STEM ...] [--build DIR]``: the side-by-side comparison.

A module of its own so that ``python -m`` does not run a module the package has already
imported (:mod:`resetlab.paper.results`, whose :func:`~resetlab.paper.results.compare_stems`
it calls).

Its arguments are checked first: a stem that has no ``expected/<stem>.csv`` (a path, ``../x``),
a ``--build`` that is not a folder, no checkout, a bad option are each one line on stderr with
exit code 2 (:func:`resetlab.paper.runner.run_command`); 1 still means a mismatch with the paper
(or a stem whose results are missing or unreadable: listed with the mismatches).
"""

import sys
from collections.abc import Sequence
from pathlib import Path

from . import results
from .runner import CommandParser, UsageError, run_command

__all__ = ["main"]

PROG = "python -m resetlab.paper.compare"


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: print the comparison of every (or the named) stem; 1 on a mismatch, 2 for bad input.

    Parameters
    ----------
    argv : sequence of str, optional
        ``[STEM ...] [--build DIR]``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0 if every row passes, 1 otherwise, 2 for a bad argument or no
        checkout (one line on stderr).

    Raises
    ------
    SystemExit
        With status 2 for arguments argparse refuses (one line), and 0 for ``--help``.
    """
    return run_command(PROG, _compare, argv)


def _compare(argv: Sequence[str]) -> int:
    p = CommandParser(prog=PROG, description=results.compare_stems.__doc__.splitlines()[0])
    p.add_argument("stems", nargs="*", help="notebook stems (default: the paper's, every "
                   "expected/*.csv but the library's examples)")
    p.add_argument("--build", default=None, help="build directory holding results/ "
                   "(default: build/ of the checkout)")
    args = p.parse_args(argv)
    known = sorted(x.stem for x in results.expected_dir().glob("*.csv"))
    unknown = [s for s in args.stems if s not in known]
    if unknown:
        raise UsageError(f"no expected/<stem>.csv for {unknown}; the stems are {known}")
    if args.build is not None and (not args.build or not Path(args.build).is_dir()):
        raise UsageError(f"--build {args.build!r} is not a folder")
    return results.compare_stems(args.stems, args.build)


if __name__ == "__main__":
    sys.exit(main())
