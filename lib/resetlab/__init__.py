"""resetlab: reset-control analysis and simulation, and a reproduction suite.

The library computes the describing-function (HOSIDF) analysis of reset
elements with a shaping filter in the trigger path, designs CgLp elements,
analyses dual-loop (damping + tracking) reset control systems, and simulates
them as a sampled controller runs them.
"""

from . import cases, claims_time, expected, experiment, lti, metrics, plant, units
from .calibration import calibrate_plant
from .cases import (
    case_cglp,
    case_loop_blocks,
    case_shaping,
    case_spec,
    paper_case,
    tracking_controller,
)
from .experiment import (
    MeasuredResponse,
    ResponseCharacteristics,
    calibrate_amplitude_noise,
    measure_responses,
    response_characteristics,
    tracking_rms,
)
from .hosidf import hosidf, trigger_phase
from .loop import DualLoop, LoopMargins, PseudoSensitivity, UnstableLoopError
from .lti import (
    FractionalLeadLag,
    RationalFit,
    fit_rational,
    fractional_lead_lag,
    frequency_response,
    lead_lag,
    lowpass,
    notch,
    nrc,
    nrc_gain,
    pi_controller,
    shaping_filter,
)
from .plant import ModalPlant, Mode, load_plant
from .reset import CgLp, ResetElement, cglp_omega_r, clegg, design_cglp, gfore, pfore
from .simulate import (
    DiscreteLoop,
    SimulationDivergedError,
    SimulationResult,
    discretise,
    harmonic,
    resets_per_period,
    simulate,
    simulate_many,
    simulate_reset_element,
    sine_reference,
    triangle_reference,
)

__version__ = "0.1.0"

__all__ = [
    "cases",
    "expected",
    "lti",
    "units",
    "metrics",
    "plant",
    "DualLoop",
    "LoopMargins",
    "PseudoSensitivity",
    "UnstableLoopError",
    "ModalPlant",
    "Mode",
    "load_plant",
    "case_cglp",
    "case_loop_blocks",
    "paper_case",
    "case_shaping",
    "case_spec",
    "tracking_controller",
    "hosidf",
    "trigger_phase",
    "FractionalLeadLag",
    "RationalFit",
    "fit_rational",
    "fractional_lead_lag",
    "frequency_response",
    "lead_lag",
    "lowpass",
    "notch",
    "nrc",
    "nrc_gain",
    "pi_controller",
    "shaping_filter",
    "CgLp",
    "ResetElement",
    "cglp_omega_r",
    "clegg",
    "design_cglp",
    "gfore",
    "pfore",
    "DiscreteLoop",
    "SimulationDivergedError",
    "SimulationResult",
    "discretise",
    "harmonic",
    "resets_per_period",
    "calibrate_plant",
    "simulate",
    "simulate_many",
    "simulate_reset_element",
    "sine_reference",
    "triangle_reference",
    "experiment",
    "claims_time",
    "MeasuredResponse",
    "ResponseCharacteristics",
    "calibrate_amplitude_noise",
    "measure_responses",
    "response_characteristics",
    "tracking_rms",
]
