"""The scorecard's command line: score controller files beside the paper's seven cases.

``python -m resetlab.paper.scorecard SPEC.json [...] [--out DIR] [--workers N | --scheduler
ADDRESS] [--quick]`` (or ``python -m resetlab.paper.scorecard_cli``): each controller file
(:mod:`resetlab.paper.spec`) scored beside Cases 1-7 on the calibrated stage
(:func:`resetlab.paper.scorecard.score_beside_cases`), the side-by-side table printed, and
``<DIR>/results/scorecard_cards.csv`` and ``<DIR>/figures/scorecard_cards.png`` (and
``.pdf``) written; ``DIR`` defaults to ``build/runs/scorecard``. The plant variations of
every card run through one Dask client (:func:`resetlab.sweep.executor`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from ..loop import UnstableLoopError
from ..plotting import save_figure
from ..sweep import executor
from .figures import scorecard_figure
from .results import find_root
from .scorecard import score_beside_cases, scorecard_table, write_scorecards_csv
from .spec import SpecError, SpecTypeError

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: score controller files beside the paper's seven cases.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default ``sys.argv[1:]``): ``SPEC.json ... [--out DIR] [--workers N |
        --scheduler ADDRESS] [--quick]``.

    Returns
    -------
    int
        0, or 2 for a bad controller file, an unstable controller or a file error (the
        message printed); argparse exits with 2 for bad arguments.
    """
    p = argparse.ArgumentParser(prog="python -m resetlab.paper.scorecard",
                                description=main.__doc__.splitlines()[0])
    p.add_argument("specs", nargs="*", metavar="SPEC.json", help="controller files to score")
    p.add_argument("--out", default=None, help="output folder (default build/runs/scorecard)")
    p.add_argument("--workers", type=int, default=1, help="local Dask workers (1: no Dask)")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    p.add_argument("--quick", action="store_true", help="the notebooks' quick grids")
    args = p.parse_args(argv)
    if args.workers < 1:
        p.error(f"--workers must be >= 1; got {args.workers}")
    out = Path(args.out) if args.out else find_root() / "build" / "runs" / "scorecard"

    try:
        with executor(scheduler=args.scheduler,
                      workers=None if args.scheduler else args.workers) as mapper:
            cards = score_beside_cases(args.specs, quick=args.quick, map=mapper)
    except (SpecError, SpecTypeError, UnstableLoopError, OSError) as exc:
        print(f"scorecard: {exc}")
        return 2
    print(scorecard_table(cards))
    print(write_scorecards_csv(cards, out / "results" / "scorecard_cards.csv"))
    for path in save_figure(scorecard_figure(cards), out, "scorecard", "cards", close=True):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
