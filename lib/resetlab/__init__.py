"""resetlab: reset-control analysis and simulation.

The library computes the describing-function (HOSIDF) analysis of reset
elements with a shaping filter in the trigger path, designs CgLp elements and
shaping filters, analyses general reset control loops (pre-filter, reset element
with a parallel linear path, post-filter, optional inner damping loop; the
paper's dual loop is one of them) with their margins, pseudo-sensitivity,
reset-instant reliability and frequency-domain stability test, tunes them, and
simulates them as a sampled controller runs them, on any plant: a model, a model
with a pure delay, or measured frequency-response data (for the analysis; a
fitted model of it for the simulation).

The reproduction suite of the paper this library grew from is the
subpackage :mod:`resetlab.paper`. Every submodule and name is imported on first use
(:mod:`resetlab._lazy`): ``import resetlab`` loads nothing until it is used.

Examples
--------
>>> import numpy as np
>>> import resetlab as rl
>>> from resetlab.units import hz_to_rad
>>> cg = rl.design_cglp(np.deg2rad(15), hz_to_rad(316.2), hz_to_rad(205.548), gamma=0.0)
>>> round(float(np.rad2deg(np.angle(cg.hosidf(np.array([hz_to_rad(316.2)]), 1)[0]))), 6)
15.0
"""

from ._lazy import attach

__version__ = "0.2.0"

_SUBMODULES = (
    "design",
    "experiment",
    "frf",
    "hysteresis",
    "lti",
    "margins",
    "noise",
    "plant",
    "reliability",
    "signals",
    "sim",
    "stability",
    "sweep",
    "units",
    "warnings",
)
_EXPORTS = {
    "cglp": ("CgLp", "cglp_omega_r", "design_cglp"),
    "design": (
        "ShapingDesign",
        "TunedLoop",
        "design_shaping_max_phase",
        "shaping_constraints",
        "tune_loop",
    ),
    "experiment": (
        "MeasuredResponse",
        "measure_resets",
        "measure_responses",
        "tracking_rms",
        "tracking_run",
    ),
    "frf": ("PlantFit", "as_frd", "estimate_delay", "fit_plant", "load_frf", "save_frf"),
    "hosidf": ("hosidf", "trigger_phase"),
    "hysteresis": ("MajorLoop", "PrandtlIshlinskii"),
    "loop": ("DualLoop", "PseudoSensitivity", "ResetLoop", "UnstableLoopError"),
    "loopfile": ("load_loop", "loop_from_dict", "loop_to_dict", "save_loop"),
    "lti": (
        "FractionalLeadLag",
        "RationalFit",
        "evaluate",
        "fit_rational",
        "fractional_lead_lag",
        "lead_lag",
        "lowpass",
        "notch",
        "nrc",
        "nrc_gain",
        "pi_controller",
        "shaping_filter",
    ),
    "margins": ("LoopMargins", "loop_margins", "max_admissible_gain", "max_gain_with_s_peak"),
    "noise": ("NoiseSpectrum", "noise_from_psd"),
    "plant": ("DelayedPlant", "ModalPlant", "Mode", "load_plant", "save_plant"),
    "reliability": ("TriggerReliability", "trigger_reliability"),
    "reset": ("ResetElement", "clegg", "gfore", "pfore"),
    "signals": (
        "harmonic",
        "mean_resets_per_period",
        "sine_reference",
        "triangle_reference",
    ),
    "sim": (
        "DiscreteLoop",
        "SimulationDivergedError",
        "SimulationResult",
        "discretise",
        "simulate",
        "simulate_many",
        "simulate_reset_element",
    ),
    "stability": ("ResetStability", "reset_stability", "theta_n"),
    "sweep": ("SweepError", "item_seeds", "monte_carlo_plants", "plant_grid"),
    "warnings": ("DataWarning", "ResetlabWarning", "SamplingWarning"),
}
# resetlab.paper, the suite, is not among them: the core never imports it (``import
# resetlab.paper`` does, and binds it here as any subpackage)
__getattr__, __dir__, __all__ = attach(__name__, _SUBMODULES, _EXPORTS)
