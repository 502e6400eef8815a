"""resetlab.paper: the reproduction suite of Natu, Hu and HosseinNia's dual-loop CgLp paper.

Built on the general library :mod:`resetlab` (imports go one way: no core
module imports this package). It holds the paper's data and procedures:

- :mod:`~resetlab.paper.cases`: Tables II, IV, V (the seven cases), III and VI,
  the sample time and the NRC constants; :func:`paper_case`;
- :mod:`~resetlab.paper.stage`: the calibrated P-621.1CD model (package data);
- :mod:`~resetlab.paper.calibration`: the fit of that model to Table VI;
- :mod:`~resetlab.paper.tuning`: the paper's tuning procedure;
- :mod:`~resetlab.paper.claims`: the paper's claims as code with verdicts;
- :mod:`~resetlab.paper.results`: ``expected/``, ``build/results/`` and their comparison;
- :mod:`~resetlab.paper.runner`: a notebook run with papermill, parameters checked;
- :mod:`~resetlab.paper.figures`: one function per paper figure, in the paper's colours;
- :mod:`~resetlab.paper.spec`: controllers as JSON files (the seven cases ship as such);
- :mod:`~resetlab.paper.scorecard`: a controller's measures beside the paper's seven cases
  (``python -m resetlab.paper.scorecard`` is its command line).

Every submodule and name is imported on first use (:mod:`resetlab._lazy`), so the runner
and the comparison command line start without the analysis modules.
"""

from .._lazy import attach

_SUBMODULES = ("calibration", "cases", "claims", "results", "spec", "tuning")
_EXPORTS = {
    "calibration": ("calibrate_plant",),
    "cases": (
        "CASES",
        "SAMPLE_TIME",
        "case_cglp",
        "case_loop_blocks",
        "case_shaping",
        "case_spec",
        "paper_case",
        "tracking_controller",
    ),
    "spec": (
        "ControllerSpec",
        "SpecError",
        "SpecTypeError",
        "load_spec",
        "paper_spec",
        "save_spec",
        "spec_of_case",
    ),
    "stage": ("load_stage",),
    "tuning": ("tune_case",),
}
__getattr__, __dir__, __all__ = attach(__name__, _SUBMODULES, _EXPORTS)
