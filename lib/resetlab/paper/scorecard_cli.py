"""The scorecard's command line: score controller files beside the paper's seven cases.

``python -m resetlab.paper.scorecard SPEC.json [...] [--out DIR] [--workers N | --scheduler
ADDRESS] [--cases K,K,...] [--quick]`` (or ``python -m resetlab.paper.scorecard_cli``): each
controller file (:mod:`resetlab.paper.spec`) scored beside Cases 1-7 (or the cases
``--cases`` names) on the calibrated stage
(:func:`resetlab.paper.scorecard.score_beside_cases`), the side-by-side table printed, and
``<DIR>/results/scorecard_cards.csv`` and ``<DIR>/figures/scorecard_cards.png`` (and
``.pdf``) written; ``DIR`` defaults to ``build/runs/scorecard``. The plant variations of
every card run through one Dask client (:func:`resetlab.sweep.executor`).

Every user error (a missing, unreadable or invalid controller file, an unstable controller,
a bad option or scheduler address, an output folder that is a file, no checkout to put the
default output folder in) is one line on stderr with exit code 2, before anything is scored
where it can be told then (:func:`resetlab.paper.runner.run_command`).
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Sequence
from pathlib import Path

from ..loop import UnstableLoopError
from ..plotting import save_figure
from ..sweep import executor
from .figures import scorecard_figure
from .results import find_root
from .runner import CommandParser, UsageError, checking_arguments, run_command
from .scorecard import (
    PAPER_CASES,
    check_cases,
    score_beside_cases,
    scorecard_table,
    write_scorecards_csv,
)
from .spec import SpecError, SpecTypeError, load_spec

__all__ = ["main"]

PROG = "python -m resetlab.paper.scorecard"


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: score controller files beside the paper's seven cases.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default ``sys.argv[1:]``): ``SPEC.json ... [--out DIR] [--workers N |
        --scheduler ADDRESS] [--cases K,K,...] [--quick]``.

    Returns
    -------
    int
        0, or 2 for a user error: a missing, unreadable or invalid controller file, an
        unstable controller, a bad option or scheduler address, a file error, no checkout
        (one line on stderr; the message of a controller it could not score also on stdout,
        beside the table).

    Raises
    ------
    SystemExit
        With status 2 for arguments argparse refuses (one line; ``--cases`` naming a case
        that is not one of 1-7, or one twice), and 0 for ``--help``.
    """
    return run_command(PROG, _score, argv, user_errors=(SpecError, SpecTypeError,
                                                        UnstableLoopError))


def _score(argv: Sequence[str]) -> int:
    p = CommandParser(prog=PROG, description=main.__doc__.splitlines()[0])
    p.add_argument("specs", nargs="*", metavar="SPEC.json", help="controller files to score")
    p.add_argument("--out", default=None, help="output folder (default build/runs/scorecard)")
    p.add_argument("--workers", type=int, default=None,
                   help="local Dask workers (default 1: no Dask)")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    p.add_argument("--cases", type=_cases, default=PAPER_CASES, metavar="K,K,...",
                   help="the paper's cases to score beside, e.g. 1,7 (default 1-7)")
    p.add_argument("--quick", action="store_true", help="the notebooks' quick grids")
    args = p.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        p.error(f"--workers must be >= 1; got {args.workers}")
    if args.workers is not None and args.scheduler is not None:
        p.error("give --workers (a local cluster) or --scheduler (a running one), not both")
    out = Path(args.out) if args.out is not None else find_root() / "build" / "runs" / "scorecard"
    if args.out == "" or any(f.exists() and not f.is_dir() for f in (out, *out.parents)):
        raise UsageError(f"--out {args.out!r} must name a folder (not a file, nor inside one)")
    for spec in args.specs:  # each file read before a cluster starts or a card is scored
        try:
            load_spec(spec).loop()  # a bad field, or a base-linear loop that is unstable
        except (SpecError, SpecTypeError, UnstableLoopError, OSError) as exc:
            print(f"scorecard: {exc}")  # also beside the table, where it was printed before
            raise
        except (ValueError, TypeError) as exc:  # a file that is not UTF-8 text
            raise UsageError(f"SPEC.json {spec!r}: {exc}") from exc
    with contextlib.ExitStack() as stack:
        option = "--scheduler" if args.scheduler is not None else "--workers"
        try:
            with checking_arguments(option):
                mapper = stack.enter_context(executor(
                    scheduler=args.scheduler,
                    workers=None if args.scheduler is not None else (args.workers or 1)))
        except ConnectionError as exc:  # no scheduler answers at the address
            raise UsageError(f"{option}: {exc}") from exc
        try:
            cards = score_beside_cases(args.specs, cases=args.cases, quick=args.quick,
                                       map=mapper)
        except (SpecError, SpecTypeError, UnstableLoopError) as exc:
            print(f"scorecard: {exc}")
            raise
    print(scorecard_table(cards))
    print(write_scorecards_csv(cards, out / "results" / "scorecard_cards.csv"))
    for path in save_figure(scorecard_figure(cards), out, "scorecard", "cards", close=True):
        print(path)
    return 0


def _cases(text: str) -> list[int]:
    """``--cases``: paper cases of 1-7, comma-separated (checked by :func:`check_cases`)."""
    try:
        cases = [int(k) for k in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give paper cases of 1-7, comma-separated "
                                         "(1,7)") from None
    try:
        return check_cases(cases)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: {exc}") from None


if __name__ == "__main__":
    raise SystemExit(main())
