"""The committed designs: ``make design`` writes them, ``make all`` scores and checks them.

The automatic design (:func:`resetlab.paper.autodesign.design_case8`) is a search of
minutes, not a step of the paper's reproduction, so it does not run in ``make all``. ``make
design`` runs it (seeded: the same files byte for byte on every run, serially or on a
cluster) and writes into ``designs/`` of the checkout, beside the seven paper cases'
controller files, as a designed input:

- ``case8.json``: Case 8, a controller file (:mod:`resetlab.paper.spec`; its CgLp by phase
  lead, so that the file's loop is the search's, bit for bit);
- ``case7_constrained.json``: Case 7 with ``k_p`` and the first notch retuned under the same
  constraints (the like-for-like baseline of Case 8), a controller file too;
- ``search.json``: what the search did and found (schema :data:`SEARCH_SCHEMA`): its budget
  and seed, the evaluations by outcome, the winner's searched parameters and gains, what
  binds, the runner-ups. No timing: the file depends on the seed and the code alone;
- ``front.json``: the multi-objective search of :mod:`resetlab.paper.pareto` (schema
  :data:`FRONT_SCHEMA`): its budget and seed, the evaluations by outcome, every design of
  the front with its objectives, and how Case 9 was picked;
- ``case9.json``: Case 9, the front's best-tracking design with Case 7's worst GM over the
  plant grid (and at least 5 dB), confirmed in the virtual experiment (a controller file; not
  written when no design was confirmed, which ``front.json`` then says).

The ``quick`` budget writes the same files into ``designs/quick/`` in seconds; the
tests rebuild those and compare them byte for byte (the full search is too long for a test).
The ``design`` notebook reads the files (:func:`load_designs`), checks Case 8's constraints
again by routes the search does not use and confirms it in the virtual experiment.

``python -m resetlab.paper.designs [--budget full|quick] [--seed N] [--workers N]
[--scheduler ADDRESS] [--out DIR]`` is the command line ``make design`` calls.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from .._files import write_text
from .._validate import describe
from ..sweep import executor
from .autodesign import BUDGETS, AutoDesign, case7_constrained, design_case8
from .design_space import SEARCH_SPACE, design_spec
from .pareto import Case9, Front, design_front, pick_case9
from .results import find_root
from .spec import ControllerSpec, load_spec, spec_to_json

__all__ = ["SEARCH_SCHEMA", "FRONT_SCHEMA", "SEED", "CONFIRM", "FILES", "Designs",
           "designs_dir", "write_designs", "load_designs", "search_record", "front_record",
           "main"]

#: The schema name of ``search.json``.
SEARCH_SCHEMA = "resetlab.design-search/1"
#: The committed designs' seed and confirmation (``make design``).
SEED = 0
CONFIRM = "margins"
#: The schema name of ``front.json``.
FRONT_SCHEMA = "resetlab.design-front/1"
#: The files of a design folder (``case9.json`` only where a Case 9 was confirmed).
FILES = ("case8.json", "case7_constrained.json", "search.json", "front.json", "case9.json")


def designs_dir(budget: str = "full", root: Path | str | None = None) -> Path:
    """``<root>/designs`` (full budget) or ``<root>/designs/quick`` (quick budget).

    Parameters
    ----------
    budget : {"full", "quick"}
        The search budget of the folder's designs.
    root : path, optional
        The checkout (:func:`resetlab.paper.results.find_root`).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        If ``budget`` is not a key of :data:`~resetlab.paper.autodesign.BUDGETS`.
    FileNotFoundError
        If no checkout is found.
    """
    if budget not in BUDGETS:
        raise ValueError(f"budget must be one of {sorted(BUDGETS)}; got {describe(budget)}")
    folder = find_root(root) / "designs"
    return folder if budget == "full" else folder / budget


def _plain(value: object) -> object:
    """JSON-ready: tuples as lists, numpy scalars as Python numbers."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        return value.item()
    return value


def search_record(design: AutoDesign, constrained: tuple[dict, float], seed: int,
                  confirm: str) -> dict:
    """``search.json``'s contents for a search's result (no timing).

    Parameters
    ----------
    design : AutoDesign
        The result of :func:`~resetlab.paper.autodesign.design_case8`.
    constrained : (dict, float)
        Case 7's constrained baseline, ``(parameters, k_p)``
        (:func:`~resetlab.paper.autodesign.case7_constrained`).
    seed : int
        The search's seed.
    confirm : str
        What the simulation confirmed.

    Returns
    -------
    dict
    """
    h = design.history
    return _plain({
        "schema": SEARCH_SCHEMA,
        "budget": h.budget, "seed": int(seed), "confirm": confirm,
        "popsize": h.popsize, "maxiter": h.maxiter, "evaluations": h.evaluations,
        "generations": h.generations, "feasible": h.feasible, "rejected": h.rejected,
        "best_cost": list(h.best_cost), "best_rejected_hz": h.best_rejected_hz,
        "polish_evaluations": h.polish_evaluations, "polish_gain_hz": h.polish_gain_hz,
        "candidates_tried": h.candidates_tried, "message": h.message,
        "case8": {"parameters": design.parameters, "k_p": design.k_p,
                  "binding": list(design.binding), "at_bounds": list(design.at_bounds),
                  "local_scan": {k: list(v) for k, v in design.local_scan.items()}},
        "runner_ups": [{"parameters": c.parameters, "k_p": c.k_p,
                        "search_omega_b_hz": c.search_omega_b_hz,
                        "violated": list(c.check.violated), "confirmed": c.confirmed,
                        "margins_confirmed": c.margins_confirmed}
                       for c in design.runner_ups],
        "case7_constrained": {"parameters": constrained[0], "k_p": constrained[1]},
        "files": {"case8": FILES[0], "case7_constrained": FILES[1]},
    })


def front_record(front: Front, case9: Case9) -> dict:
    """``front.json``'s contents (no timing).

    Parameters
    ----------
    front : Front
        :func:`~resetlab.paper.pareto.design_front`'s result.
    case9 : Case9
        :func:`~resetlab.paper.pareto.pick_case9`'s result.

    Returns
    -------
    dict
    """
    sim = case9.simulation
    picked = case9.index
    return _plain({**front.to_dict(), "schema": FRONT_SCHEMA, "case9": {
        "index": picked, "bound_gm_db": case9.bound_gm_db, "bound_pm_deg": case9.bound_pm_deg,
        "case7_worst_pm_deg": case9.case7_worst_pm_deg,
        "eligible": case9.eligible, "tried": list(case9.tried),
        "measured": None if sim is None else {
            "omega_b_hz": sim.omega_b_hz, "pm_deg": sim.pm_deg, "gm_db": sim.gm_db,
            "s_peak_db": sim.s_peak_db, "resets_max": sim.resets_max},
        "design": None if case9.point is None else case9.point.to_dict(),
        "file": FILES[4] if picked is not None else None}})


def _constrained_spec(parameters: dict, k_p: float) -> ControllerSpec:
    """Case 7's constrained baseline as a controller file's contents."""
    return design_spec(parameters, k_p, name="Case 7 (constrained)", description=(
        "Case 7 (Tables II, IV, V) with k_p and the first notch retuned by "
        "resetlab.paper.autodesign.case7_constrained under PM >= 60 deg, GM >= 6 dB, peak "
        "|S_er,1| <= 6 dB and two resets per period over 20-300 Hz."))


def write_designs(out: Path | str, *, budget: str = "full", seed: int = SEED,
                  map: Callable = map, plant=None) -> tuple[AutoDesign, list[Path]]:
    """Run the automatic design and write its files (:data:`FILES`) into ``out``.

    Parameters
    ----------
    out : path
        The folder (created).
    budget : {"full", "quick"}
        The search budget (:data:`~resetlab.paper.autodesign.BUDGETS`).
    seed : int
        The search's seed (>= 0).
    map : callable
        Map-like ``map(function, items)`` for the evaluations (a Dask sweep to spread them:
        :func:`resetlab.sweep.executor`); the files do not depend on it.
    plant : optional
        The plant; default the calibrated stage.

    Returns
    -------
    (AutoDesign, list of pathlib.Path)
        The design and the files written.
    """
    out = Path(out)
    design = design_case8(plant, budget=budget, seed=seed, map=map, confirm=CONFIRM)
    constrained = case7_constrained(plant, budget=budget, map=map)
    front = design_front(plant, budget=budget, seed=seed, map=map,
                         start=[(design.parameters, design.k_p), constrained])
    case9 = pick_case9(front, plant)
    texts = {FILES[0]: spec_to_json(design.controller),
             FILES[1]: spec_to_json(_constrained_spec(*constrained)),
             FILES[2]: json.dumps(search_record(design, constrained, seed, CONFIRM), indent=2,
                                  allow_nan=False) + "\n",
             FILES[3]: json.dumps(front_record(front, case9), indent=2, allow_nan=False) + "\n"}
    if case9.point is not None:
        texts[FILES[4]] = spec_to_json(case9.controller())
    elif (out / FILES[4]).exists():
        (out / FILES[4]).unlink()  # a Case 9 of an earlier run: no longer this search's
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in texts.items():
        write_text(out / name, text)
        paths.append(out / name)
    return design, paths


@dataclass(frozen=True)
class Designs:
    """The committed designs of one folder (:func:`load_designs`).

    Attributes
    ----------
    folder : pathlib.Path
        Where they are.
    case8 : ControllerSpec
        Case 8's controller file.
    case7_constrained : ControllerSpec
        Case 7 retuned under the same constraints.
    search : dict
        ``search.json`` (schema :data:`SEARCH_SCHEMA`).
    front : dict
        ``front.json`` (schema :data:`FRONT_SCHEMA`).
    case9 : ControllerSpec or None
        Case 9's controller file (None where the search confirmed no Case 9).
    """

    folder: Path
    case8: ControllerSpec
    case7_constrained: ControllerSpec
    search: dict
    front: dict
    case9: ControllerSpec | None

    @property
    def case9_path(self) -> Path | None:
        """Case 9's controller file (None without a Case 9)."""
        return None if self.case9 is None else self.folder / FILES[4]

    @property
    def case8_path(self) -> Path:
        """Case 8's controller file."""
        return self.folder / FILES[0]

    @property
    def constrained_parameters(self) -> tuple[dict, float]:
        """Case 7's constrained baseline as ``(searched parameters, k_p)``."""
        c = self.search["case7_constrained"]
        return dict(c["parameters"]), float(c["k_p"])


def _check_record(data: object, path: Path, schema: str, what: str,
                  keys: tuple[str, ...]) -> dict:
    """``data`` of schema ``schema`` with every field of ``keys``, or a ValueError naming
    ``path`` and what is wrong."""
    if not isinstance(data, dict) or data.get("schema") != schema:
        raise ValueError(f"{path}: not a {what} (schema {schema!r})")
    for key in keys:
        if key not in data:
            raise ValueError(f"{path}: the field {key!r} is missing")
    return data


def _check_search(data: object, path: Path) -> dict:
    data = _check_record(data, path, SEARCH_SCHEMA, "design search record",
                         ("budget", "seed", "confirm", "evaluations", "case8",
                          "case7_constrained"))
    for name in ("case8", "case7_constrained"):
        params = data[name].get("parameters") if isinstance(data[name], dict) else None
        if not isinstance(params, dict) or set(params) != set(SEARCH_SPACE):
            raise ValueError(f"{path}: {name}.parameters must hold the keys of SEARCH_SPACE")
        k_p = data[name].get("k_p")
        if isinstance(k_p, bool) or not isinstance(k_p, int | float) or not (
                math.isfinite(k_p) and k_p > 0):
            raise ValueError(f"{path}: {name}.k_p must be a number > 0; got {describe(k_p)}")
    return data


def load_designs(folder: Path | str | None = None) -> Designs:
    """Read the committed designs of ``folder`` (default ``designs/`` of the checkout).

    Parameters
    ----------
    folder : path, optional
        A folder :func:`write_designs` wrote.

    Returns
    -------
    Designs

    Raises
    ------
    FileNotFoundError
        If a file is missing (the message says to run ``make design``).
    ValueError
        If ``search.json`` is malformed; a controller file's errors as
        :func:`~resetlab.paper.spec.load_spec`.
    """
    folder = designs_dir() if folder is None else Path(folder)
    for name in FILES[:4]:
        if not (folder / name).is_file():
            raise FileNotFoundError(f"{folder / name}: no such design file; `make design` "
                                    "writes it")
    search = _check_search(_read_json(folder / FILES[2]), folder / FILES[2])
    front = _check_front(_read_json(folder / FILES[3]), folder / FILES[3])
    picked = front["case9"]["index"] is not None
    if picked and not (folder / FILES[4]).is_file():
        raise FileNotFoundError(f"{folder / FILES[4]}: no such design file, though "
                                f"{FILES[3]} picked a Case 9; `make design` writes it")
    return Designs(folder, load_spec(folder / FILES[0]), load_spec(folder / FILES[1]),
                   search, front, load_spec(folder / FILES[4]) if picked else None)


def _read_json(path: Path) -> object:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a JSON file: {exc}") from None


def _check_front(data: object, path: Path) -> dict:
    data = _check_record(data, path, FRONT_SCHEMA, "design front record",
                         ("budget", "seed", "objectives", "grid_points", "points", "case9"))
    index = data["case9"].get("index") if isinstance(data["case9"], dict) else "missing"
    if index is not None and (isinstance(index, bool) or not isinstance(index, int)
                              or not 0 <= index < len(data["points"])):
        raise ValueError(f"{path}: case9.index must be null or the index of a point of the "
                         f"front (0..{len(data['points']) - 1}); got {describe(index)}")
    return data


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: run the design and write its files; exit 0, or 2 for bad arguments.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (``--budget``, ``--seed``, ``--workers``, ``--scheduler``, ``--out``);
        default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    SystemExit
        With status 2 for bad arguments (argparse's error), and 0 for ``--help``.
    """
    import argparse

    p = argparse.ArgumentParser(prog="python -m resetlab.paper.designs",
                                description="Run the automatic design (Case 8) and write "
                                            "its files (make design).")
    p.add_argument("--budget", choices=sorted(BUDGETS), default="full")
    p.add_argument("--seed", type=int, default=SEED)
    p.add_argument("--workers", type=int, default=1,
                   help="local worker processes (1: serially in this process)")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler's address instead")
    p.add_argument("--out", default=None,
                   help="output folder (default designs/, designs/quick for --budget quick)")
    args = p.parse_args(argv)
    if args.seed < 0:
        p.error(f"--seed must be >= 0; got {args.seed}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1; got {args.workers}")
    out = Path(args.out) if args.out else designs_dir(args.budget)
    where = ({"scheduler": args.scheduler} if args.scheduler
             else {"workers": args.workers})
    t0 = time.perf_counter()
    with executor(**where) as run:
        design, paths = write_designs(out, budget=args.budget, seed=args.seed, map=run)
    h = design.history
    where_text = args.scheduler or (f"{args.workers} workers" if args.workers > 1 else "serially")
    front = json.loads((out / FILES[3]).read_text(encoding="utf-8"))
    print(f"{h.evaluations} evaluations ({h.evaluations / h.time_s:.0f} per second, "
          f"{where_text}); Case 8: omega_b {design.omega_b_hz:.1f} Hz; front: "
          f"{front['evaluations']} evaluations, {len(front['points'])} designs, Case 9 "
          f"{'confirmed' if front['case9']['index'] is not None else 'not found'}; "
          f"{time.perf_counter() - t0:.1f} s in all")
    for path in paths:
        print(f"wrote {os.path.relpath(path)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
