"""resetlab.paper: the reproduction suite of Natu, Hu and HosseinNia's dual-loop CgLp paper.

Built on the general library :mod:`resetlab` (imports go one way: no core
module imports this package). It holds the paper's data and procedures:

- :mod:`~resetlab.paper.cases`: the seven cases as controller files (Tables II, IV, V),
  Tables III and VI, the sample time and the NRC constants; :func:`paper_spec`,
  :func:`paper_case`;
- :mod:`~resetlab.paper.stage`: the calibrated P-621.1CD model (package data);
- :mod:`~resetlab.paper.calibration`: the fit of that model to Table VI;
- :mod:`~resetlab.paper.tuning`: the paper's tuning procedure;
- :mod:`~resetlab.paper.claims`: the paper's claims as code with verdicts;
- :mod:`~resetlab.paper.results`: ``expected/``, ``build/results/`` and their comparison;
- :mod:`~resetlab.paper.runner`: a notebook run with papermill, parameters checked;
- :mod:`~resetlab.paper.figures`: one function per paper figure, in the paper's colours;
- :mod:`~resetlab.paper.spec`: controllers as JSON files, the one description of a
  controller of the suite (the seven cases ship as such);
- :mod:`~resetlab.paper.scorecard`: a controller's measures beside the paper's seven cases
  (``python -m resetlab.paper.scorecard`` is its command line).

Every submodule and name is imported on first use (:mod:`resetlab._lazy`), so the runner
and the comparison command line start without the analysis modules.

The notebooks' tools need the paper extra (``pip install 'resetlab[paper]'``: papermill,
nbformat, nbconvert, latex2mathml, ipykernel): the runner and the report import them where
they use them, and without them say so in one line. ``import resetlab.paper`` and
:func:`load_stage` need the core's dependencies only.
"""

from .._lazy import attach

_SUBMODULES = ("calibration", "cases", "claims", "results", "spec", "tuning")
_EXPORTS = {
    "calibration": ("calibrate_plant",),
    "cases": (
        "CASES",
        "PHASE_LEAD_DEG",
        "SAMPLE_TIME",
        "case_cglp",
        "case_shaping",
        "paper_case",
        "paper_spec",
    ),
    "spec": (
        "ControllerSpec",
        "SpecError",
        "SpecTypeError",
        "load_spec",
        "save_spec",
    ),
    "stage": ("load_stage",),
    "tuning": ("tune_case",),
}
__getattr__, __dir__, __all__ = attach(__name__, _SUBMODULES, _EXPORTS)
