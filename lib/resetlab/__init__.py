"""resetlab: reset-control analysis and simulation, and a reproduction suite.

The library computes the describing-function (HOSIDF) analysis of reset
elements with a shaping filter in the trigger path, designs CgLp elements,
analyses dual-loop (damping + tracking) reset control systems, and simulates
them as a sampled controller runs them.
"""

from . import cases, expected, lti, units
from .cases import case_cglp, case_shaping, case_spec, tracking_controller
from .hosidf import hosidf, trigger_phase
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
from .reset import CgLp, ResetElement, cglp_omega_r, clegg, design_cglp, gfore, pfore

__version__ = "0.1.0"

__all__ = [
    "cases",
    "expected",
    "lti",
    "units",
    "case_cglp",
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
]
