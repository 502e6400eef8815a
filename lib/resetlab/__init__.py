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
subpackage :mod:`resetlab.paper` (imported on first use of ``resetlab.paper``).

Examples
--------
>>> import numpy as np
>>> import resetlab as rl
>>> from resetlab.units import hz_to_rad
>>> cg = rl.design_cglp(np.deg2rad(15), hz_to_rad(316.2), hz_to_rad(205.548), gamma=0.0)
>>> round(float(np.rad2deg(np.angle(cg.hosidf(np.array([hz_to_rad(316.2)]), 1)[0]))), 6)
15.0
"""

from importlib import import_module

from . import (
    design,
    experiment,
    frf,
    hysteresis,
    lti,
    margins,
    noise,
    plant,
    reliability,
    signals,
    sim,
    stability,
    sweep,
    units,
)
from .cglp import CgLp, cglp_omega_r, design_cglp
from .design import (
    ShapingDesign,
    TunedLoop,
    design_shaping_max_phase,
    shaping_constraints,
    tune_loop,
)
from .experiment import (
    AmplitudeNoiseCalibration,
    MeasuredResponse,
    calibrate_amplitude_noise,
    measure_resets,
    measure_responses,
    tracking_rms,
    tracking_run,
)
from .frf import PlantFit, as_frd, estimate_delay, fit_plant, load_frf, save_frf
from .hosidf import hosidf, trigger_phase
from .hysteresis import MajorLoop, PrandtlIshlinskii
from .loop import DualLoop, PseudoSensitivity, ResetLoop, UnstableLoopError
from .lti import (
    FractionalLeadLag,
    RationalFit,
    evaluate,
    fit_rational,
    fractional_lead_lag,
    lead_lag,
    lowpass,
    notch,
    nrc,
    nrc_gain,
    pi_controller,
    shaping_filter,
)
from .margins import LoopMargins, loop_margins, max_admissible_gain
from .noise import NoiseSpectrum, noise_from_psd
from .plant import DelayedPlant, ModalPlant, Mode, load_plant, save_plant
from .reliability import TriggerReliability, trigger_reliability
from .reset import ResetElement, clegg, gfore, pfore
from .signals import (
    harmonic,
    mean_resets_per_period,
    resets_per_period,
    sine_reference,
    triangle_reference,
)
from .sim import (
    DiscreteLoop,
    SimulationDivergedError,
    SimulationResult,
    discretise,
    simulate,
    simulate_many,
    simulate_reset_element,
)
from .stability import ResetStability, reset_stability, theta_n
from .sweep import SweepError, item_seeds, monte_carlo_plants, plant_grid

__version__ = "0.2.0"

__all__ = [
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
    "CgLp",
    "cglp_omega_r",
    "design_cglp",
    "ShapingDesign",
    "TunedLoop",
    "design_shaping_max_phase",
    "shaping_constraints",
    "tune_loop",
    "AmplitudeNoiseCalibration",
    "MeasuredResponse",
    "calibrate_amplitude_noise",
    "measure_resets",
    "measure_responses",
    "tracking_rms",
    "tracking_run",
    "PlantFit",
    "as_frd",
    "estimate_delay",
    "fit_plant",
    "load_frf",
    "save_frf",
    "hosidf",
    "trigger_phase",
    "MajorLoop",
    "PrandtlIshlinskii",
    "DualLoop",
    "PseudoSensitivity",
    "ResetLoop",
    "UnstableLoopError",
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
    "LoopMargins",
    "loop_margins",
    "max_admissible_gain",
    "NoiseSpectrum",
    "noise_from_psd",
    "DelayedPlant",
    "ModalPlant",
    "Mode",
    "load_plant",
    "save_plant",
    "ResetElement",
    "clegg",
    "gfore",
    "pfore",
    "TriggerReliability",
    "trigger_reliability",
    "ResetStability",
    "reset_stability",
    "theta_n",
    "SweepError",
    "item_seeds",
    "monte_carlo_plants",
    "plant_grid",
    "harmonic",
    "mean_resets_per_period",
    "resets_per_period",
    "sine_reference",
    "triangle_reference",
    "DiscreteLoop",
    "SimulationDivergedError",
    "SimulationResult",
    "discretise",
    "simulate",
    "simulate_many",
    "simulate_reset_element",
]


def __getattr__(name: str):
    """``resetlab.paper`` is imported on first access (the core never imports it)."""
    if name == "paper":
        return import_module(".paper", __name__)
    raise AttributeError(f"module 'resetlab' has no attribute {name!r}")
