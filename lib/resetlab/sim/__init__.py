"""Simulation of a sampled reset control loop as an FPGA runs it.

- :mod:`~resetlab.sim.discrete`: Tustin controllers, exact ZOH plant with its
  delay, the closed loop assembled into one discrete system (:func:`discretise`,
  :class:`DiscreteLoop`: discretise once, simulate many times; :func:`sampling_unchecked`
  for a study of many candidate loops);
- :mod:`~resetlab.sim.kernel`: the numba kernel;
- :mod:`~resetlab.sim.run`: :func:`simulate`, :func:`simulate_many`,
  :func:`simulate_reset_element` and :class:`SimulationResult`.
"""

from .discrete import (
    ClosedLoopMatrices,
    DiscreteLoop,
    DiscretePlant,
    discretise,
    sampling_unchecked,
)
from .run import (
    DIVERGENCE_BOUND,
    SimulationDivergedError,
    SimulationResult,
    simulate,
    simulate_many,
    simulate_reset_element,
)

__all__ = [
    "ClosedLoopMatrices",
    "DiscreteLoop",
    "DiscretePlant",
    "discretise",
    "sampling_unchecked",
    "DIVERGENCE_BOUND",
    "SimulationDivergedError",
    "SimulationResult",
    "simulate",
    "simulate_many",
    "simulate_reset_element",
]
